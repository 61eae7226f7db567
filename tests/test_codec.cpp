// Codec stages and the stream container: round trips, closed-loop identity, hostile input.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "bitstream.h"
#include "connectivity.h"
#include "format.h"
#include "framecodec.h"
#include "golomb.h"
#include "hdmc.h"
#include "quantizer.h"
#include "rangecoder.h"
#include "test_util.h"

using namespace hdmc;

namespace {
// Every configuration in both paper-mode versions the encoder writes: 1 on request, 4 by default.
struct PaperCase {
    Config c;
    uint32_t version;
};
std::vector<PaperCase> paper_versions() {
    std::vector<PaperCase> out;
    for (uint32_t version : {1u, 4u})
        for (const Config& c : all_configs())
            out.push_back({c, version});
    return out;
}
} // namespace

TEST_CASE("packet checksums are zlib's CRC-32") {
    const char* check = "123456789"; // the standard check input
    CHECK(crc32(reinterpret_cast<const uint8_t*>(check), 9) == 0xcbf43926u);
    std::vector<uint8_t> long_input(1000);
    for (size_t i = 0; i < long_input.size(); ++i)
        long_input[i] = uint8_t(i * 7 + 3);
    // Slicing by 8 and byte-at-a-time must agree at every split.
    uint32_t whole = crc32(long_input.data(), long_input.size());
    for (size_t split : {1u, 7u, 8u, 9u, 500u})
        CHECK(crc32(long_input.data() + split, long_input.size() - split,
                    crc32(long_input.data(), split)) == whole);
}

TEST_CASE("quantizer follows eq. 1 and never overloads") {
    const double step = 0.25;
    double x[] = {0.0, 0.124, 0.125, 0.126, -0.125, -0.126, 1.0, -3.37};
    int64_t q[8];
    REQUIRE(quantize(q, x, 8, step));
    CHECK(q[0] == 0);
    CHECK(q[1] == 0);
    CHECK(q[2] == 1); // floor(0.5 + 0.5): ties go away from zero
    CHECK(q[3] == 1);
    CHECK(q[4] == -1);
    CHECK(q[5] == -1);
    CHECK(q[6] == 4);
    CHECK(q[7] == -13);

    // Huge inputs keep |x - x^| <= step / 2: the quantizer has no outermost bin.
    std::mt19937_64 rng(7);
    for (int i = 0; i < 10000; ++i) {
        double s = std::ldexp(1.0, int(rng() % 40) - 20);
        double v = std::ldexp(double(rng() % 1000000) - 500000.0, int(rng() % 60));
        if (std::fabs(v) / s >= 1e15) continue; // beyond double's integer precision
        int64_t qi;
        REQUIRE(quantize(&qi, &v, 1, s));
        double back;
        dequantize(&back, &qi, 1, s);
        CHECK(std::fabs(v - back) <= s / 2 * (1 + 1e-12));
    }
    double bad[] = {NAN};
    CHECK_FALSE(quantize(q, bad, 1, step));
    double too_big[] = {1e300};
    CHECK_FALSE(quantize(q, too_big, 1, 1e-10));
}

TEST_CASE("range coder round-trips three-symbol streams and rescales counts") {
    std::mt19937 rng(1);
    std::vector<uint32_t> symbols;
    // Like a frame's symbols: a skewed 0/1 stream with a rare EOF (an EOF per 5000 symbols).
    for (int i = 0; i < 300000; ++i)
        symbols.push_back(i % 5000 == 4999 ? 2 : (rng() % 5 == 0));
    std::vector<uint8_t> out;
    FrequencyModel enc_model(3, true);
    {
        RangeEncoder rc(out);
        for (uint32_t s : symbols)
            rc.encode(enc_model, s);
        rc.finish();
    }
    // Entropy of the 0/1 source is H(0.2) = 0.722 bits: the model adapted to it.
    CHECK(out.size() * 8 < symbols.size() * 0.74);
    FrequencyModel dec_model(3, true);
    RangeDecoder rd(out.data(), out.size());
    for (size_t i = 0; i < symbols.size(); ++i) {
        uint32_t s = rd.decode(dec_model);
        REQUIRE(s == symbols[i]);
    }
    CHECK(rd.consistent());
    // 0 is the most frequent symbol: its count hit 2^16-1 and was halved; EOF's was not.
    CHECK(enc_model.c0 < 0xffff);
    CHECK(enc_model.c2 == 1 + 60);
}

TEST_CASE("rescaling halves the 0/1 counts, keeps EOF and never reaches zero") {
    FrequencyModel m(3, true);
    for (int i = 0; i < 0xfffe - 1; ++i)
        m.update(0);
    CHECK(m.c0 == 0xfffe);
    m.update(2);
    m.update(0);
    CHECK(m.c0 == 0x7fff);
    CHECK(m.c1 == 1); // 1 / 2 would be 0; kept at 1 so 1 stays codable
    CHECK(m.c2 == 2);
    CHECK(m.total == 0x7fff + 1 + 2);
    FrequencyModel never(3, false);
    for (int i = 0; i < 70000; ++i)
        never.update(1);
    CHECK(never.c1 == 70001);
}

TEST_CASE("golomb k follows eq. 2 exactly") {
    // N = 10: avg = S / 10, k = max(0, ceil(log2(avg / 2))).
    CHECK(golomb_k(0, 10, 1.0, HDMC_K_FROM_INDICES) == 0);
    CHECK(golomb_k(20, 10, 1.0, HDMC_K_FROM_INDICES) == 0); // avg/2 = 1
    CHECK(golomb_k(21, 10, 1.0, HDMC_K_FROM_INDICES) == 1); // 1.05
    CHECK(golomb_k(40, 10, 1.0, HDMC_K_FROM_INDICES) == 1); // 2
    CHECK(golomb_k(41, 10, 1.0, HDMC_K_FROM_INDICES) == 2);
    CHECK(golomb_k(5120, 10, 1.0, HDMC_K_FROM_INDICES) == 8); // 256
    // Literal reading: avg of |q| * step. step 0.5: S = 40 -> avg 2 -> avg/2 = 1 -> k = 0.
    CHECK(golomb_k(40, 10, 0.5, HDMC_K_FROM_VALUES) == 0);
    CHECK(golomb_k(41, 10, 0.5, HDMC_K_FROM_VALUES) == 1);
    CHECK(golomb_k(1000, 10, 0.001, HDMC_K_FROM_VALUES) == 0);
}

TEST_CASE("golomb binarisation round-trips magnitudes, escapes included") {
    std::vector<uint64_t> mags = {0, 1, 2, 3, 7, 8, 100, 1000, 65535, 1ull << 40, (1ull << 62) - 1};
    for (uint32_t k : {0u, 1u, 3u, 10u}) {
        std::vector<uint8_t> out;
        FrequencyModel a(3), b(2);
        {
            RangeEncoder rc(out);
            GolombModels gm{&a, k == 3 ? &b : nullptr};
            for (uint64_t m : mags)
                golomb_encode(rc, gm, m, k);
            rc.finish();
        }
        FrequencyModel c(3), d(2);
        RangeDecoder rd(out.data(), out.size());
        GolombModels gm{&c, k == 3 ? &d : nullptr};
        for (uint64_t m : mags) {
            uint64_t got = 0;
            REQUIRE(golomb_decode(rd, gm, rd.decode(c), k, &got));
            CHECK(got == m);
        }
    }
}

TEST_CASE("an all-zero frame is a single flag") {
    std::vector<int64_t> q(300, 0);
    std::vector<uint8_t> out;
    EntropyModels models;
    FrameCoding coding{0, false, false};
    CHECK(encode_frame_payload(out, q.data(), q.size(), coding, models).nonzero == 0);
    CHECK(out.size() == 1);
    CHECK(out[0] == 0);
    std::vector<int64_t> back(300, 5);
    FrameCounts counts;
    EntropyModels dm;
    CHECK(decode_frame_payload(back.data(), back.size(), out.data(), out.size(), coding, dm,
                               nullptr, &counts) == HDMC_OK);
    CHECK(back == q);
    CHECK(counts.nonzero == 0);
    CHECK(counts.symbols == 0);
}

TEST_CASE("frame payload round-trips sparse, dense and absurd indices") {
    std::mt19937_64 rng(3);
    for (int trial = 0; trial < 40; ++trial) {
        size_t n = 1 + rng() % 2000;
        std::vector<int64_t> q(n, 0);
        for (size_t i = 0; i < n; ++i) {
            if (rng() % 3) continue;
            int64_t m = trial % 10 == 9 ? int64_t(rng() >> 3) : int64_t(rng() % (8 << (trial % 5)));
            q[i] = (rng() & 1) ? -m : m;
        }
        FrameCoding coding{uint32_t(trial % 6), trial % 2 == 0, trial % 3 == 0};
        EntropyModels em;
        std::vector<uint8_t> out;
        FrameCounts sent = encode_frame_payload(out, q.data(), n, coding, em);
        EntropyModels dm;
        std::vector<int64_t> back(n, 1);
        uint32_t k = 99;
        FrameCounts got;
        FrameCoding dc = coding;
        if (coding.write_k) dc.k = 0; // must come from the payload
        REQUIRE(decode_frame_payload(back.data(), n, out.data(), out.size(), dc, dm, &k, &got) ==
                HDMC_OK);
        CHECK(back == q);
        CHECK(k == coding.k);
        CHECK(got.nonzero == sent.nonzero);
        CHECK(got.symbols == sent.symbols);
    }
}

TEST_CASE("connectivity round-trips") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    make_sample(pos, idx, 12, 16, 1);
    uint32_t v = uint32_t(pos.size() / 3);
    std::vector<uint8_t> delta, traversal;
    encode_connectivity(delta, idx.data(), idx.size(), v, false);
    encode_connectivity(traversal, idx.data(), idx.size(), v, true);
    CHECK(delta[0] == hdmc::format::kConnectivityDelta);
    CHECK(traversal[0] == hdmc::format::kConnectivityTraversal);
    CHECK(delta.size() < idx.size() * 4 / 2); // modelling pays on a real mesh
    CHECK(traversal.size() * 3 < delta.size());
    std::vector<uint32_t> back(idx.size());
    REQUIRE(decode_connectivity(back.data(), back.size(), v, delta.data(), delta.size(), false) ==
            HDMC_OK);
    CHECK(back == idx);
    CHECK(decode_connectivity(back.data(), back.size(), v - 1, delta.data(), delta.size(), false) ==
          HDMC_ERROR_CORRUPT);
    REQUIRE(decode_connectivity(back.data(), back.size(), v, traversal.data(), traversal.size(),
                                true) == HDMC_OK);
    CHECK(same_triangles(back, idx));
    CHECK(back != idx); // the traversal does reorder, which is why same_triangles exists
    // Versions before 3 do not know the method.
    CHECK(decode_connectivity(back.data(), back.size(), v, traversal.data(), traversal.size(),
                              false) == HDMC_ERROR_CORRUPT);
}

TEST_CASE("traversal connectivity keeps awkward meshes") {
    // Two components, a degenerate and a repeated triangle, a non-manifold edge shared by three
    // triangles, a flipped neighbour, an isolated vertex (9) and a boundary everywhere.
    const std::vector<uint32_t> idx = {0, 1, 2, 2, 1, 3, 1, 0, 4,  5, 6, 7,  7, 6, 8,  6, 5, 8,
                                       2, 2, 3, 0, 1, 2, 1, 2, 10, 1, 3, 11, 2, 1, 12, 3, 4, 0};
    const uint32_t v = 13;
    std::vector<uint8_t> out;
    encode_connectivity(out, idx.data(), idx.size(), v, true);
    REQUIRE(out[0] == hdmc::format::kConnectivityTraversal);
    std::vector<uint32_t> back(idx.size());
    REQUIRE(decode_connectivity(back.data(), back.size(), v, out.data(), out.size(), true) ==
            HDMC_OK);
    CHECK(same_triangles(back, idx));
    CHECK(!same_triangles(back, {0, 2, 1, 2, 1, 3, 1, 0, 4,  5, 6, 7,  7, 6, 8,  6, 5, 8,
                                 2, 2, 3, 0, 1, 2, 1, 2, 10, 1, 3, 11, 2, 1, 12, 3, 4, 0}));
}

TEST_CASE("traversal connectivity decoder survives hostile payloads") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    make_sample(pos, idx, 6, 8, 1);
    uint32_t v = uint32_t(pos.size() / 3);
    std::vector<uint8_t> good;
    encode_connectivity(good, idx.data(), idx.size(), v, true);
    std::vector<uint32_t> back(idx.size());
    for (size_t n = 0; n < good.size(); ++n) // every truncation
        decode_connectivity(back.data(), back.size(), v, good.data(), n, true);
    std::mt19937 rng(7);
    size_t rejected = 0;
    for (int i = 0; i < 3000; ++i) {
        std::vector<uint8_t> bad = good;
        bad[1 + rng() % (bad.size() - 1)] ^= uint8_t(1 + rng() % 255);
        hdmc_result r =
            decode_connectivity(back.data(), back.size(), v, bad.data(), bad.size(), true);
        REQUIRE((r == HDMC_OK || r == HDMC_ERROR_CORRUPT));
        if (r == HDMC_OK)
            for (uint32_t x : back)
                REQUIRE(x < v);
        rejected += r != HDMC_OK;
    }
    CHECK(rejected > 0);
}

TEST_CASE("encoder reconstruction equals decoder output for every structure") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 23;
    make_sample(pos, idx, 10, 12, frames);
    size_t v = pos.size() / 3 / frames;
    for (const PaperCase& pc : paper_versions()) {
        const Config& c = pc.c;
        const uint32_t version = pc.version;
        CAPTURE(c.name);
        CAPTURE(version);
        hdmc_encode_options o = options_for(c, 0.002);
        o.paper_version = version;
        std::vector<uint8_t> stream;
        std::vector<float> recon(pos.size());
        std::vector<hdmc_frame_info> info(frames);
        REQUIRE(encode(stream, pos, idx, v, frames, o, recon.data(), info.data()) == HDMC_OK);

        std::vector<float> decoded(pos.size(), -1.0f);
        REQUIRE(hdmc_decode(decoded.data(), decoded.size(), stream.data(), stream.size()) ==
                HDMC_OK);
        CHECK(std::memcmp(decoded.data(), recon.data(), recon.size() * sizeof(float)) == 0);

        hdmc_error_metrics m;
        REQUIRE(hdmc_measure_error(&m, pos.data(), decoded.data(), v, frames) == HDMC_OK);
        // Orthonormal transform: each coordinate error is a sum of per-coefficient errors of at
        // most step/2, so the per-coordinate RMS is at most step/2 (plus float rounding).
        CHECK(m.rms_coordinate <= 0.002 / 2 + 1e-6);
        CHECK(m.rms > 0);

        std::vector<uint32_t> tri(idx.size());
        REQUIRE(hdmc_decode_connectivity(tri.data(), tri.size(), stream.data(), stream.size()) ==
                HDMC_OK);
        CHECK(tri == idx);

        hdmc_stream_info si;
        REQUIRE(hdmc_read_info(&si, stream.data(), stream.size()) == HDMC_OK);
        CHECK(si.version == version);
        CHECK(si.domain == (version == 4 ? HDMC_DOMAIN_COEFFICIENTS : HDMC_DOMAIN_POSITIONS));
        CHECK(si.structure == c.structure);
        CHECK(si.vertex_count == v);
        CHECK(si.frame_count == frames);
        CHECK(si.total_bytes == stream.size());
        size_t payload = 0;
        for (auto& f : info)
            payload += f.payload_bytes;
        CHECK(payload < stream.size());
    }
}

TEST_CASE("decoder gives the same frames in any request order") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 31;
    make_sample(pos, idx, 8, 10, frames);
    size_t v = pos.size() / 3 / frames;
    std::mt19937 rng(11);
    for (const PaperCase& pc : paper_versions()) {
        const Config& c = pc.c;
        const uint32_t version = pc.version;
        CAPTURE(c.name);
        CAPTURE(version);
        std::vector<uint8_t> stream;
        std::vector<float> recon(pos.size());
        hdmc_encode_options o = options_for(c, 0.003);
        o.paper_version = version;
        REQUIRE(encode(stream, pos, idx, v, frames, o, recon.data(), nullptr) == HDMC_OK);
        hdmc_decoder* d = nullptr;
        REQUIRE(hdmc_decoder_create(&d, stream.data(), stream.size()) == HDMC_OK);
        std::vector<float> frame(v * 3);
        std::vector<uint32_t> order(frames);
        for (uint32_t i = 0; i < frames; ++i)
            order[i] = i; // display order first
        for (int pass = 0; pass < 3; ++pass) {
            for (uint32_t f : order) {
                REQUIRE(hdmc_decoder_decode_frame(d, f, frame.data(), frame.size()) == HDMC_OK);
                CHECK(std::memcmp(frame.data(), recon.data() + size_t(f) * v * 3,
                                  frame.size() * sizeof(float)) == 0);
            }
            std::shuffle(order.begin(), order.end(), rng);
        }
        CHECK(hdmc_decoder_decode_frame(d, frames, frame.data(), frame.size()) ==
              HDMC_ERROR_FRAME_RANGE);
        CHECK(hdmc_decoder_decode_frame(d, 0, frame.data(), frame.size() - 1) ==
              HDMC_ERROR_BUFFER_TOO_SMALL);
        hdmc_decoder_destroy(d);
    }
}

TEST_CASE("a still sequence costs one flag byte per predicted frame") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 10;
    make_sample(pos, idx, 8, 10, 1);
    size_t v = pos.size() / 3;
    std::vector<float> still;
    for (uint32_t f = 0; f < frames; ++f)
        still.insert(still.end(), pos.begin(), pos.end());
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    o.step = 0.01;
    std::vector<uint8_t> stream;
    std::vector<hdmc_frame_info> info(frames);
    REQUIRE(encode(stream, still, idx, v, frames, o, nullptr, info.data()) == HDMC_OK);
    for (uint32_t f = 1; f < frames; ++f)
        CHECK(info[f].payload_bytes == 1);
}

TEST_CASE("encoder rejects bad arguments") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    make_sample(pos, idx, 4, 5, 2);
    size_t v = pos.size() / 6;
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    std::vector<uint8_t> stream;
    o.step = 0;
    CHECK(encode(stream, pos, idx, v, 2, o, nullptr, nullptr) == HDMC_ERROR_INVALID_ARGUMENT);
    o.step = 0.01;
    o.b_frames = 0;
    CHECK(encode(stream, pos, idx, v, 2, o, nullptr, nullptr) == HDMC_ERROR_INVALID_ARGUMENT);
    o.b_frames = 1;
    std::vector<uint32_t> bad = idx;
    bad[4] = uint32_t(v);
    CHECK(encode(stream, pos, bad, v, 2, o, nullptr, nullptr) == HDMC_ERROR_INVALID_ARGUMENT);
    std::vector<float> nan = pos;
    nan[7] = NAN;
    CHECK(encode(stream, nan, idx, v, 2, o, nullptr, nullptr) == HDMC_ERROR_INVALID_ARGUMENT);
    size_t written = 0;
    std::vector<uint8_t> small(16);
    CHECK(hdmc_encode(small.data(), small.size(), &written, pos.data(), v, 2, idx.data(),
                      idx.size() / 3, &o, nullptr, nullptr) == HDMC_ERROR_BUFFER_TOO_SMALL);
}

TEST_CASE("decoder rejects every truncation with a distinct error") {
    for (const Config& c : all_configs()) {
        CAPTURE(c.name);
        std::vector<uint8_t> stream = small_stream(options_for(c, 0.01));
        for (size_t len = 0; len < stream.size(); ++len) {
            // A fresh allocation of exactly len bytes, so AddressSanitizer sees any over-read.
            std::vector<uint8_t> cut(stream.begin(), stream.begin() + len);
            hdmc_stream_info info;
            hdmc_result r = hdmc_read_info(&info, cut.empty() ? nullptr : cut.data(), cut.size());
            CAPTURE(len);
            CHECK(r != HDMC_OK);
            CHECK((r == HDMC_ERROR_TRUNCATED || r == HDMC_ERROR_CHECKSUM));
        }
        std::vector<uint8_t> longer = stream;
        longer.push_back(0);
        hdmc_stream_info info;
        CHECK(hdmc_read_info(&info, longer.data(), longer.size()) == HDMC_ERROR_TRAILING_DATA);
    }
}

TEST_CASE("decoder reports bad magic, newer versions and checksum failures") {
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    o.step = 0.01;
    std::vector<uint8_t> stream = small_stream(o);
    hdmc_stream_info info;
    std::vector<uint8_t> s = stream;
    s[0] = 'X';
    CHECK(hdmc_read_info(&info, s.data(), s.size()) == HDMC_ERROR_BAD_MAGIC);
    s = stream;
    s[4] = HDMC_FORMAT_VERSION + 1;
    CHECK(hdmc_read_info(&info, s.data(), s.size()) == HDMC_ERROR_UNSUPPORTED_VERSION);
    s = stream;
    s[9] ^= 1; // vertex count
    CHECK(hdmc_read_info(&info, s.data(), s.size()) == HDMC_ERROR_CHECKSUM);
    s = stream;
    s[s.size() - 6] ^= 0x10; // inside the last packet's payload
    CHECK(hdmc_read_info(&info, s.data(), s.size()) == HDMC_ERROR_CHECKSUM);
    std::vector<float> out(100000);
    CHECK(hdmc_decode(out.data(), out.size(), s.data(), s.size()) == HDMC_ERROR_CHECKSUM);
}

TEST_CASE("decoder survives 10000 random corruptions, checksums repaired or not") {
    std::mt19937 rng(2024);
    std::vector<std::vector<uint8_t>> streams;
    for (const Config& c : all_configs())
        streams.push_back(small_stream(options_for(c, 0.01)));
    int accepted = 0, rejected = 0;
    for (int trial = 0; trial < 10000; ++trial) {
        std::vector<uint8_t> s = streams[trial % streams.size()];
        damage_bytes(s, rng);
        // Half the trials repair every CRC so that the payload decoders see the damage.
        if (trial % 2) refresh_checksums(s);
        std::vector<uint8_t> exact(s); // exact-size allocation for AddressSanitizer
        std::vector<float> out(20000);
        hdmc_result r = hdmc_decode(out.data(), out.size(), exact.data(), exact.size());
        if (r == HDMC_OK) {
            ++accepted;
        } else {
            ++rejected;
            CHECK(r < 0);
            CHECK(std::strlen(hdmc_result_message(r)) > 0);
        }
    }
    CHECK(rejected > 5000);
    MESSAGE("corrupted streams accepted: " << accepted << ", rejected: " << rejected);
}

// Golden streams freeze format versions 1 and 4 of paper mode: the encoder must reproduce them
// byte for byte, and they must keep decoding, to what the encoder reconstructs. Version 1 is
// written only on request (paper_version), as before version 4 existed. Regenerate (only on a
// deliberate format change, with a new version) with HDMC_UPDATE_GOLDEN=1.
TEST_CASE("encoder reproduces the version-1 and version-4 golden streams") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    make_sample(pos, idx, 4, 6, 12); // small_stream's input
    const size_t v = pos.size() / 3 / 12;
    for (const PaperCase& pc : paper_versions()) {
        const Config& c = pc.c;
        const uint32_t version = pc.version;
        CAPTURE(c.name);
        CAPTURE(version);
        // Version 4 at a finer step than version 1's 0.01, at which this sample's P frames are
        // nearly all zero: its goldens exercise the coefficient-domain prediction.
        hdmc_encode_options o = options_for(c, version == 1 ? 0.01 : 0.002);
        o.paper_version = version;
        std::vector<uint8_t> stream;
        std::vector<float> recon(pos.size());
        REQUIRE(encode(stream, pos, idx, v, 12, o, recon.data(), nullptr) == HDMC_OK);
        std::vector<uint8_t> golden =
            golden_stream("v" + std::to_string(version) + "-" + c.name, stream);
        CHECK(golden == stream);
        hdmc_stream_info info;
        REQUIRE(hdmc_read_info(&info, golden.data(), golden.size()) == HDMC_OK);
        CHECK(info.version == version);
        std::vector<float> out(size_t(info.vertex_count) * 3 * info.frame_count);
        REQUIRE(hdmc_decode(out.data(), out.size(), golden.data(), golden.size()) == HDMC_OK);
        CHECK(std::memcmp(out.data(), recon.data(), out.size() * sizeof(float)) == 0);
    }
    // Without paper_version, paper mode writes version 4; other values are refused.
    hdmc_encode_options o = options_for(all_configs()[0], 0.002);
    std::vector<uint8_t> stream;
    REQUIRE(encode(stream, pos, idx, v, 12, o, nullptr, nullptr) == HDMC_OK);
    CHECK(stream[4] == hdmc::format::kVersion4);
    for (uint32_t bad : {2u, 3u, 5u}) {
        o.paper_version = bad;
        CHECK(encode(stream, pos, idx, v, 12, o, nullptr, nullptr) == HDMC_ERROR_INVALID_ARGUMENT);
    }
}
