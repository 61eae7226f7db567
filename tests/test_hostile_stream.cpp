// Hostile stream headers (issue #15, item 4): counts that the bytes after the header cannot
// justify must be refused before the decoder sizes anything by them, and V, which the bytes
// cannot bound, through the caller's memory budget.
#include <chrono>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include "test_util.h"

namespace {

constexpr size_t kOffsetVertices = 8, kOffsetFrames = 12, kOffsetTriangles = 16;
constexpr size_t kBudget = size_t(256) << 20; // the bound for every reproducer

std::vector<unsigned char> sample_stream(hdmc_mode mode, uint32_t rings = 4, uint32_t segments = 6,
                                         uint32_t frames = 10) {
    size_t v = hdmc_sample_vertex_count(rings, segments);
    size_t t = hdmc_sample_triangle_count(rings, segments);
    std::vector<float> positions(v * 3 * frames);
    std::vector<uint32_t> indices(t * 3);
    hdmc_generate_sample(positions.data(), indices.data(), rings, segments, frames);
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    o.mode = mode;
    o.step = 0.002;
    std::vector<unsigned char> s(hdmc_encode_bound(v, frames, t));
    size_t written = 0;
    REQUIRE(hdmc_encode(s.data(), s.size(), &written, positions.data(), v, frames, indices.data(),
                        t, &o, nullptr, nullptr) == HDMC_OK);
    s.resize(written);
    return s;
}

// A header field replaced, with the header CRC made valid again (FORMAT.md 2).
std::vector<unsigned char> patched(std::vector<unsigned char> s, size_t offset, uint32_t value) {
    std::memcpy(&s[offset], &value, 4);
    uint32_t crc = hdmc::crc32(s.data(), hdmc::format::kHeaderBytes - 4);
    std::memcpy(&s[hdmc::format::kHeaderBytes - 4], &crc, 4);
    return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Creates a decoder and decodes every frame; the first error, or HDMC_OK.
hdmc_result decode_everything(const std::vector<unsigned char>& s, hdmc_concealment concealment,
                              size_t max_memory) {
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    o.concealment = concealment;
    o.max_memory = max_memory;
    hdmc_decoder* d = nullptr;
    hdmc_result r = hdmc_decoder_create_with_options(&d, s.data(), s.size(), &o);
    if (r != HDMC_OK) return r;
    const hdmc_stream_info* info = hdmc_decoder_info(d);
    std::vector<float> frame(size_t(info->vertex_count) * 3);
    for (uint32_t f = 0; f < info->frame_count && r == HDMC_OK; ++f)
        r = hdmc_decoder_decode_frame(d, f, frame.data(), frame.size());
    hdmc_decoder_destroy(d);
    return r;
}

// A paper-mode stream put together by hand: V = 1, T = 0, and one packet per entry of
// `packets` (type, index, references), each with the one-byte all-zero payload.
struct Packet {
    hdmc_frame_type type;
    uint32_t index;
    std::vector<uint32_t> references;
};
std::vector<unsigned char> forged_stream(const std::vector<Packet>& packets, uint32_t frame_count) {
    std::vector<uint8_t> s;
    hdmc::ByteWriter w(s);
    s.insert(s.end(), hdmc::format::kMagic, hdmc::format::kMagic + 4);
    w.u8(hdmc::format::kVersion1);
    w.u8(hdmc::format::kModePaper);
    w.u8(hdmc::format::kStructureIpp);
    w.u8(0);
    w.u32(1);
    w.u32(frame_count);
    w.u32(0);
    w.f64(0.01);
    w.u32(1);
    w.u32(8);
    w.u32(hdmc::crc32(s.data(), s.size()));
    const uint8_t connectivity[1] = {hdmc::format::kConnectivityDelta};
    w.varint(1);
    w.bytes(connectivity, 1);
    w.u32(hdmc::crc32(connectivity, 1));
    for (const Packet& p : packets) {
        size_t start = s.size();
        w.u8(uint32_t(p.type) | uint32_t(p.references.size()) << 4);
        w.varint(p.index);
        for (uint32_t r : p.references)
            w.varint(r);
        w.varint(1);
        w.u8(0);
        w.u32(hdmc::crc32(s.data() + start, s.size() - start));
    }
    return std::vector<unsigned char>(s.begin(), s.end());
}

} // namespace

TEST_CASE("hostile counts in a valid header end in a distinct error, fast, before allocating") {
    struct Case {
        const char* field;
        size_t offset;
        uint32_t value;
    };
    const Case cases[] = {{"V", kOffsetVertices, HDMC_MAX_VERTICES},
                          {"T", kOffsetTriangles, HDMC_MAX_TRIANGLES},
                          {"F", kOffsetFrames, HDMC_MAX_FRAMES}};
    for (hdmc_mode mode : {HDMC_MODE_PAPER, HDMC_MODE_BEST}) {
        const std::vector<unsigned char> clean = sample_stream(mode);
        for (const Case& c : cases)
            for (hdmc_concealment conceal : {HDMC_CONCEAL_NONE, HDMC_CONCEAL_REPEAT}) {
                CAPTURE(mode);
                CAPTURE(c.field);
                CAPTURE(conceal);
                const std::vector<unsigned char> s = patched(clean, c.offset, c.value);
                hdmc_stream_info info;
                hdmc_result expected;
                if (c.offset == kOffsetFrames) {
                    // 2^24 packets cannot fit in a few hundred bytes: refused whatever the budget.
                    CHECK(hdmc_read_info(&info, s.data(), s.size()) == HDMC_ERROR_TRUNCATED);
                    expected = HDMC_ERROR_TRUNCATED;
                } else {
                    REQUIRE(hdmc_read_info(&info, s.data(), s.size()) == HDMC_OK);
                    // Paper mode never decodes the connectivity, so a hostile T costs it nothing.
                    bool harmless = mode == HDMC_MODE_PAPER && c.offset == kOffsetTriangles;
                    CHECK((hdmc_decoder_memory(&info) <= kBudget) == harmless);
                    expected = harmless ? HDMC_OK : HDMC_ERROR_MEMORY_LIMIT;
                }
                auto t0 = std::chrono::steady_clock::now();
                CHECK(decode_everything(s, conceal, kBudget) == expected);
                CHECK(seconds_since(t0) < 2.0);
            }
    }
}

TEST_CASE("the frame count is bounded exactly by the smallest packet") {
    // Eight I frames of 8 bytes each: the smallest packets there are.
    std::vector<Packet> packets;
    for (uint32_t f = 0; f < 8; ++f)
        packets.push_back({HDMC_FRAME_I, f, {}});
    std::vector<unsigned char> s = forged_stream(packets, 8);
    hdmc_stream_info info;
    REQUIRE(hdmc_read_info(&info, s.data(), s.size()) == HDMC_OK);
    CHECK(info.total_bytes - info.header_bytes - info.connectivity_bytes == 8 * 8);
    CHECK(decode_everything(s, HDMC_CONCEAL_NONE, 0) == HDMC_OK);
    // One frame more than the bytes can carry.
    std::vector<unsigned char> more = patched(s, kOffsetFrames, 9);
    CHECK(hdmc_read_info(&info, more.data(), more.size()) == HDMC_ERROR_TRUNCATED);
    // The concealing decoder takes it: frame 8 is lost and concealed.
    CHECK(decode_everything(more, HDMC_CONCEAL_REPEAT, 0) == HDMC_OK);
    // A payload is never empty (its flags byte): a zero size is corrupt, not a 7-byte packet.
    // The first packet loses its payload and the header one frame, so that the count fits.
    std::vector<unsigned char> empty = patched(s, kOffsetFrames, 7);
    size_t first = info.header_bytes + info.connectivity_bytes; // type, index, size, payload, crc
    empty[first + 2] = 0;
    empty.erase(empty.begin() + ptrdiff_t(first) + 3);
    uint32_t crc = hdmc::crc32(empty.data() + first, 3);
    std::memcpy(&empty[first + 3], &crc, 4);
    CHECK(hdmc_read_info(&info, empty.data(), empty.size()) == HDMC_ERROR_CORRUPT);
}

TEST_CASE("a raw connectivity block must hold exactly the header's triangles") {
    // Paper mode ignores the connectivity when decoding frames, so the block can be swapped for
    // a raw one of the same triangles; T one more than the block holds is then corrupt.
    std::vector<unsigned char> s = sample_stream(HDMC_MODE_PAPER);
    hdmc_stream_info info;
    REQUIRE(hdmc_read_info(&info, s.data(), s.size()) == HDMC_OK);
    std::vector<uint32_t> indices(size_t(info.triangle_count) * 3);
    REQUIRE(hdmc_decode_connectivity(indices.data(), indices.size(), s.data(), s.size()) ==
            HDMC_OK);
    std::vector<uint8_t> raw{hdmc::format::kConnectivityRaw};
    hdmc::ByteWriter w(raw);
    for (uint32_t i : indices)
        w.u32(i);
    std::vector<uint8_t> out(s.begin(), s.begin() + hdmc::format::kHeaderBytes);
    hdmc::ByteWriter o(out);
    o.varint(raw.size());
    o.bytes(raw.data(), raw.size());
    o.u32(hdmc::crc32(raw.data(), raw.size()));
    size_t packets = info.header_bytes + info.connectivity_bytes;
    out.insert(out.end(), s.begin() + ptrdiff_t(packets), s.end());
    std::vector<unsigned char> swapped(out.begin(), out.end());

    REQUIRE(hdmc_read_info(&info, swapped.data(), swapped.size()) == HDMC_OK);
    std::vector<uint32_t> again(indices.size());
    REQUIRE(hdmc_decode_connectivity(again.data(), again.size(), swapped.data(), swapped.size()) ==
            HDMC_OK);
    CHECK(again == indices);
    for (uint32_t t : {info.triangle_count + 1, info.triangle_count - 1, HDMC_MAX_TRIANGLES}) {
        std::vector<unsigned char> bad = patched(swapped, kOffsetTriangles, t);
        CHECK(hdmc_read_info(&info, bad.data(), bad.size()) == HDMC_ERROR_CORRUPT);
        CHECK(decode_everything(bad, HDMC_CONCEAL_REPEAT, 0) == HDMC_ERROR_CORRUPT);
    }
}

TEST_CASE("the memory budget is checked against hdmc_decoder_memory, to the byte") {
    for (const char* name :
         {"v1-ipp", "v1-ibp3", "v1-hmocc", "v2-best-ibp3", "v3-best-ltr4", "v3-best-hmocc"}) {
        CAPTURE(name);
        std::string path = std::string(HDMC_SOURCE_DIR "/tests/golden/") + name + ".hdmc";
        std::ifstream in(path, std::ios::binary);
        REQUIRE(in);
        std::vector<unsigned char> s((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
        hdmc_stream_info info;
        REQUIRE(hdmc_read_info(&info, s.data(), s.size()) == HDMC_OK);
        size_t need = hdmc_decoder_memory(&info);
        for (hdmc_concealment c : {HDMC_CONCEAL_NONE, HDMC_CONCEAL_EXTRAPOLATE}) {
            CHECK(decode_everything(s, c, need) == HDMC_OK);
            CHECK(decode_everything(s, c, need - 1) == HDMC_ERROR_MEMORY_LIMIT);
            CHECK(decode_everything(s, c, 0) == HDMC_OK);
        }
        hdmc_decoder_options o;
        hdmc_decoder_options_default(&o);
        CHECK(o.max_memory == 0);
        o.max_memory = need - 1;
        std::vector<float> all(size_t(info.vertex_count) * 3 * info.frame_count);
        CHECK(hdmc_decode_with_options(all.data(), all.size(), s.data(), s.size(), &o) ==
              HDMC_ERROR_MEMORY_LIMIT);
        o.max_memory = need;
        CHECK(hdmc_decode_with_options(all.data(), all.size(), s.data(), s.size(), &o) == HDMC_OK);
        // The caller's buffer is checked first.
        CHECK(hdmc_decode(all.data(), all.size() - 1, s.data(), s.size()) ==
              HDMC_ERROR_BUFFER_TOO_SMALL);
    }
    CHECK(std::string(hdmc_result_message(HDMC_ERROR_MEMORY_LIMIT)).find("memory limit") !=
          std::string::npos);
}

TEST_CASE("hdmc_decoder_memory is linear in V, T and F") {
    for (hdmc_mode mode : {HDMC_MODE_PAPER, HDMC_MODE_BEST}) {
        auto at = [&](uint32_t v, uint32_t t, uint32_t f) {
            hdmc_stream_info info{};
            info.mode = mode;
            info.vertex_count = v;
            info.triangle_count = t;
            info.frame_count = f;
            return double(hdmc_decoder_memory(&info));
        };
        double per_vertex = at(2000, 100, 10) - at(1000, 100, 10);
        CHECK(per_vertex > 0);
        CHECK(at(HDMC_MAX_VERTICES, 100, 10) - at(1000, 100, 10) ==
              doctest::Approx(per_vertex * (HDMC_MAX_VERTICES - 1000) / 1000.0));
        double per_frame = at(1000, 100, 20) - at(1000, 100, 10);
        CHECK(per_frame > 0);
        CHECK(at(1000, 100, HDMC_MAX_FRAMES) - at(1000, 100, 10) ==
              doctest::Approx(per_frame * (HDMC_MAX_FRAMES - 10) / 10.0));
        double per_triangle = at(1000, 200, 10) - at(1000, 100, 10);
        CHECK((per_triangle > 0) == (mode == HDMC_MODE_BEST)); // only best mode builds a mesh
    }
}

#if !defined(__SANITIZE_ADDRESS__)
// VmHWM of /proc/self/status (peak resident memory) in bytes, or -1.
long long peak_resident() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::atoll(line.c_str() + 6) * 1024;
    return -1;
}

// The peak resident memory a child process grows by while it runs work, in bytes, or -1. The
// child resets its peak to its current size (clear_refs 5), and gives large blocks fresh pages
// (a fixed mmap threshold) and returns what the parent freed (malloc_trim), so that memory it
// reuses still counts.
long long child_peak_growth(const std::function<void()>& work) {
    int fds[2];
    if (pipe(fds) != 0) return -1;
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        mallopt(M_MMAP_THRESHOLD, 64 * 1024);
        malloc_trim(0);
        long long growth = -1;
        std::ofstream("/proc/self/clear_refs") << "5";
        long long before = peak_resident();
        work();
        long long after = peak_resident();
        if (before > 0 && after > 0) growth = after - before;
        ssize_t ok = write(fds[1], &growth, sizeof growth);
        _exit(ok == sizeof growth ? 0 : 1);
    }
    close(fds[1]);
    long long growth = -1;
    if (read(fds[0], &growth, sizeof growth) != sizeof growth) growth = -1;
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    return growth;
}

TEST_CASE("a decoder's peak memory stays within hdmc_decoder_memory") {
    // 64 x 1000 rings: V = 64002, big enough that the decoder's own buffers dominate the
    // process's growth. Frames decoded forwards, then backwards (reference chains), then with
    // concealment of a lost frame.
    for (hdmc_mode mode : {HDMC_MODE_PAPER, HDMC_MODE_BEST}) {
        CAPTURE(mode);
        const std::vector<unsigned char> s = sample_stream(mode, 1000, 64, 12);
        hdmc_stream_info info;
        REQUIRE(hdmc_read_info(&info, s.data(), s.size()) == HDMC_OK);
        const size_t bound = hdmc_decoder_memory(&info);
        const size_t output = size_t(info.vertex_count) * 3 * sizeof(float);
        long long growth = child_peak_growth([&] {
            hdmc_decoder_options o;
            hdmc_decoder_options_default(&o);
            o.max_memory = bound;
            hdmc_decoder* d = nullptr;
            if (hdmc_decoder_create_with_options(&d, s.data(), s.size(), &o) != HDMC_OK) _exit(2);
            std::vector<float> frame(size_t(info.vertex_count) * 3);
            for (uint32_t i = 0; i < 2 * info.frame_count; ++i) {
                uint32_t f = i < info.frame_count ? i : 2 * info.frame_count - 1 - i;
                if (hdmc_decoder_decode_frame(d, f, frame.data(), frame.size()) != HDMC_OK)
                    _exit(3);
            }
            hdmc_decoder_destroy(d);
            o.concealment = HDMC_CONCEAL_EXTRAPOLATE;
            const uint32_t lost = 3;
            o.lost_frames = &lost;
            o.lost_frame_count = 1;
            if (hdmc_decoder_create_with_options(&d, s.data(), s.size(), &o) != HDMC_OK) _exit(4);
            for (uint32_t f = info.frame_count; f-- > 0;)
                if (hdmc_decoder_decode_frame(d, f, frame.data(), frame.size()) != HDMC_OK)
                    _exit(5);
            hdmc_decoder_destroy(d);
        });
        MESSAGE("mode ", int(mode), ": V = ", info.vertex_count, ", peak growth ", growth / 1024,
                " KB, bound ", bound / 1024, " KB");
        REQUIRE(growth > 0);
        CHECK(size_t(growth) <= bound + output);
        // Loosely tight: a bound far above the real use would refuse streams for nothing.
        CHECK(size_t(growth) * 10 > bound);
    }
}
#endif

TEST_CASE("a stream keeping too many frames referenced at once is refused, not held") {
    // live I frames, each referenced again by a P frame after all of them are decoded.
    auto stream = [](uint32_t live) {
        std::vector<Packet> p;
        for (uint32_t f = 0; f < live; ++f)
            p.push_back({HDMC_FRAME_I, f, {}});
        for (uint32_t f = 0; f < live; ++f)
            p.push_back({HDMC_FRAME_P, live + f, {f}});
        return forged_stream(p, 2 * live);
    };
    for (hdmc_concealment c : {HDMC_CONCEAL_NONE, HDMC_CONCEAL_REPEAT}) {
        std::vector<unsigned char> ok = stream(HDMC_DECODER_MAX_LIVE);
        CHECK(decode_everything(ok, c, 0) == HDMC_OK);
        // Backwards and forwards again: the held frames never need more than the live ones.
        hdmc_decoder* d = nullptr;
        REQUIRE(hdmc_decoder_create(&d, ok.data(), ok.size()) == HDMC_OK);
        float xyz[3];
        for (uint32_t f = 2 * HDMC_DECODER_MAX_LIVE; f-- > 0;)
            CHECK(hdmc_decoder_decode_frame(d, f, xyz, 3) == HDMC_OK);
        for (uint32_t f = 0; f < 2 * HDMC_DECODER_MAX_LIVE; ++f)
            CHECK(hdmc_decoder_decode_frame(d, f, xyz, 3) == HDMC_OK);
        hdmc_decoder_destroy(d);
        std::vector<unsigned char> bad = stream(HDMC_DECODER_MAX_LIVE + 1);
        CHECK(decode_everything(bad, c, 0) == HDMC_ERROR_LIMIT);
    }
}
