// Helpers shared by the test files.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include <filesystem>
#include <stdlib.h>

#include "bitstream.h"
#include "format.h"
#include "hdmc.h"

struct Config {
    const char* name;
    hdmc_structure structure;
    uint32_t b_frames = 1, ltr_period = 4;
    hdmc_predictor predictor = HDMC_PREDICTOR_ZERO_ORDER;
    hdmc_k_source k_source = HDMC_K_FROM_VALUES;
    hdmc_bipred bipred = HDMC_BIPRED_AVERAGE;
    int separate = 0;
};

// Every structure and option the codec offers, one configuration each.
inline std::vector<Config> all_configs() {
    std::vector<Config> c;
    c.push_back({"ipp", HDMC_STRUCTURE_IPP});
    c.push_back({"ibp1", HDMC_STRUCTURE_IBP, 1});
    c.push_back({"ibp3", HDMC_STRUCTURE_IBP, 3});
    c.push_back({"ltr4", HDMC_STRUCTURE_LTR, 1, 4});
    c.push_back({"hmocc", HDMC_STRUCTURE_HMOCC});
    c.push_back({"base", HDMC_STRUCTURE_BASE});
    Config fo{"ipp-first-order", HDMC_STRUCTURE_IPP};
    fo.predictor = HDMC_PREDICTOR_FIRST_ORDER;
    c.push_back(fo);
    Config lit{"ipp-k-indices", HDMC_STRUCTURE_IPP};
    lit.k_source = HDMC_K_FROM_INDICES;
    c.push_back(lit);
    Config dist{"ibp2-distance", HDMC_STRUCTURE_IBP, 2};
    dist.bipred = HDMC_BIPRED_DISTANCE;
    c.push_back(dist);
    Config sep{"ltr3-first-order-separate", HDMC_STRUCTURE_LTR, 1, 3};
    sep.separate = 1;
    sep.predictor = HDMC_PREDICTOR_FIRST_ORDER;
    c.push_back(sep);
    return c;
}

inline hdmc_encode_options options_for(const Config& c, double step,
                                       hdmc_mode mode = HDMC_MODE_PAPER) {
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    o.step = step;
    o.mode = mode;
    o.structure = c.structure;
    o.b_frames = c.b_frames;
    o.ltr_period = c.ltr_period;
    o.predictor = c.predictor;
    o.k_source = c.k_source;
    o.bipred = c.bipred;
    o.separate_remainder_model = c.separate;
    return o;
}

// Whether two index lists hold the same triangles, as traversal-coded connectivity promises:
// any order, each triangle possibly rotated but never mirrored.
inline bool same_triangles(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
    if (a.size() != b.size() || a.size() % 3) return false;
    auto canonical = [](const std::vector<uint32_t>& v) {
        std::vector<std::array<uint32_t, 3>> t(v.size() / 3);
        for (size_t i = 0; i < t.size(); ++i) {
            const uint32_t* p = &v[i * 3];
            int r = p[0] <= p[1] && p[0] <= p[2] ? 0 : (p[1] <= p[2] ? 1 : 2);
            t[i] = {p[r], p[(r + 1) % 3], p[(r + 2) % 3]};
        }
        std::sort(t.begin(), t.end());
        return t;
    };
    return canonical(a) == canonical(b);
}

// The golden stream tests/golden/NAME.hdmc (rewritten from `stream` first when
// HDMC_UPDATE_GOLDEN is set: only for a deliberate format change, with a new version).
inline std::vector<uint8_t> golden_stream(const std::string& name,
                                          const std::vector<uint8_t>& stream) {
    std::string path = std::string(HDMC_SOURCE_DIR) + "/tests/golden/" + name + ".hdmc";
    if (std::getenv("HDMC_UPDATE_GOLDEN"))
        std::ofstream(path, std::ios::binary)
            .write(reinterpret_cast<const char*>(stream.data()), std::streamsize(stream.size()));
    std::ifstream in(path, std::ios::binary);
    REQUIRE_MESSAGE(in.good(), "missing golden stream " << path);
    return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
}

inline void make_sample(std::vector<float>& pos, std::vector<uint32_t>& idx, uint32_t rings,
                        uint32_t segments, uint32_t frames) {
    pos.assign(hdmc_sample_vertex_count(rings, segments) * 3 * frames, 0.0f);
    idx.assign(hdmc_sample_triangle_count(rings, segments) * 3, 0);
    hdmc_generate_sample(pos.data(), idx.data(), rings, segments, frames);
}

inline hdmc_result encode(std::vector<uint8_t>& stream, const std::vector<float>& pos,
                          const std::vector<uint32_t>& idx, size_t vertex_count, size_t frames,
                          const hdmc_encode_options& o, float* recon, hdmc_frame_info* info) {
    stream.resize(hdmc_encode_bound(vertex_count, frames, idx.size() / 3));
    size_t written = 0;
    hdmc_result r = hdmc_encode(stream.data(), stream.size(), &written, pos.data(), vertex_count,
                                frames, idx.data(), idx.size() / 3, &o, recon, info);
    stream.resize(written);
    return r;
}

// 26 vertices, 12 frames: small enough to try every truncation.
inline std::vector<uint8_t> small_stream(const hdmc_encode_options& o) {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    make_sample(pos, idx, 4, 6, 12);
    std::vector<uint8_t> s;
    encode(s, pos, idx, pos.size() / 3 / 12, 12, o, nullptr, nullptr);
    return s;
}

// 1 to 4 random edits: a flipped bit, a random byte, or a byte set to 0x00 / 0xff.
inline void damage_bytes(std::vector<uint8_t>& s, std::mt19937& rng) {
    int edits = 1 + rng() % 4;
    for (int e = 0; e < edits; ++e) {
        size_t at = rng() % s.size();
        switch (rng() % 3) {
        case 0:
            s[at] ^= uint8_t(1u << (rng() % 8));
            break;
        case 1:
            s[at] = uint8_t(rng());
            break;
        default:
            s[at] = (rng() & 1) ? 0xff : 0x00;
            break;
        }
    }
}

// Recomputes every CRC of a stream (as far as its framing still parses), so that tests can
// reach the payload decoders with damaged data. An independent walk of docs/FORMAT.md.
inline void refresh_checksums(std::vector<uint8_t>& s) {
    using namespace hdmc;
    if (s.size() < format::kHeaderBytes) return;
    uint32_t crc = crc32(s.data(), format::kHeaderBytes - 4);
    for (int i = 0; i < 4; ++i)
        s[format::kHeaderBytes - 4 + i] = uint8_t(crc >> (8 * i));
    uint32_t frames =
        uint32_t(s[12]) | uint32_t(s[13]) << 8 | uint32_t(s[14]) << 16 | uint32_t(s[15]) << 24;
    ByteReader r(s.data() + format::kHeaderBytes, s.size() - format::kHeaderBytes);
    auto put_crc = [&](size_t from, size_t to) {
        if (to + 4 > s.size()) return false;
        uint32_t c = crc32(s.data() + from, to - from);
        for (int i = 0; i < 4; ++i)
            s[to + i] = uint8_t(c >> (8 * i));
        return true;
    };
    uint64_t size = r.varint();
    size_t from = format::kHeaderBytes + r.position();
    if (r.failed() || !r.skip(size_t(size)) || !put_crc(from, from + size_t(size))) return;
    r.u32();
    for (uint32_t p = 0; p < frames; ++p) {
        size_t start = format::kHeaderBytes + r.position();
        uint32_t type = r.u8();
        r.varint();
        for (uint32_t i = 0; i < (type >> 4); ++i)
            r.varint();
        uint64_t len = r.varint();
        if (r.failed() || len > r.remaining() || !r.skip(size_t(len))) return;
        if (!put_crc(start, format::kHeaderBytes + r.position())) return;
        r.u32();
    }
}

// A folder of its own (tag) for a test file's scratch files, under one folder per run of the
// test binary that is removed, with everything in it, when the binary exits.
inline std::string test_temp_dir(const std::string& tag) {
    struct Root {
        std::string path;
        Root() {
            char t[] = "/tmp/hdmc-tests-XXXXXX";
            if (mkdtemp(t)) path = t;
        }
        ~Root() {
            std::error_code ec;
            if (!path.empty()) std::filesystem::remove_all(path, ec);
        }
    };
    static Root root;
    REQUIRE(!root.path.empty());
    std::string dir = root.path + "/" + tag;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    return dir;
}
