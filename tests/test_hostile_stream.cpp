// Hostile stream headers (issue #15, item 4): counts that the bytes after the header cannot
// justify must be refused before the decoder sizes anything by them, and V, which the bytes
// cannot bound, through the caller's memory budget.
#include <chrono>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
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

// Seconds of CPU time of this thread, which other processes disturb less than wall time.
double thread_seconds() {
    timespec t;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) == 0)
        return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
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
                double t0 = thread_seconds();
                CHECK(decode_everything(s, conceal, kBudget) == expected);
                CHECK(thread_seconds() - t0 < 2.0);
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

TEST_CASE("an encoder's peak memory stays within hdmc_encoder_memory and twice its stream") {
    // Frames of pseudo-random jitter at a fine step, so that the stream is large too; V = 16002,
    // F = 24. The caller's frames and reconstruction are allocated before the measurement.
    for (hdmc_mode mode : {HDMC_MODE_PAPER, HDMC_MODE_BEST})
        for (hdmc_structure structure : {HDMC_STRUCTURE_IPP, HDMC_STRUCTURE_IBP}) {
            CAPTURE(mode);
            CAPTURE(structure);
            const uint32_t rings = 250, segments = 64, F = 24;
            size_t V = hdmc_sample_vertex_count(rings, segments);
            size_t T = hdmc_sample_triangle_count(rings, segments);
            std::vector<float> positions(V * 3 * F), recon(V * 3 * F);
            std::vector<uint32_t> indices(T * 3);
            hdmc_generate_sample(positions.data(), indices.data(), rings, segments, F);
            std::mt19937 rng(7);
            std::uniform_real_distribution<float> jitter(-0.01f, 0.01f);
            for (float& p : positions)
                p += jitter(rng);
            hdmc_encode_options o;
            hdmc_encode_options_default(&o);
            o.mode = mode;
            o.structure = structure;
            o.step = 1e-4;
            const size_t bound = hdmc_encoder_memory(V, F, T, &o);
            size_t written = 0;
            long long growth = child_peak_growth([&] {
                // The destination's pages are touched only as far as the stream reaches.
                std::unique_ptr<unsigned char[]> out(new unsigned char[hdmc_encode_bound(V, F, T)]);
                if (hdmc_encode(out.get(), hdmc_encode_bound(V, F, T), &written, positions.data(),
                                V, F, indices.data(), T, &o, recon.data(), nullptr) != HDMC_OK)
                    _exit(2);
            });
            // The child's stream size is not visible here; encode once more to know it.
            std::vector<unsigned char> out(hdmc_encode_bound(V, F, T));
            REQUIRE(hdmc_encode(out.data(), out.size(), &written, positions.data(), V, F,
                                indices.data(), T, &o, nullptr, nullptr) == HDMC_OK);
            MESSAGE("mode ", int(mode), " structure ", int(structure), ": peak growth ",
                    growth / 1024, " KB, bound ", bound / 1024, " KB + stream ", written / 1024,
                    " KB x 3 (in memory twice while it grows, once at destination)");
            REQUIRE(growth > 0);
            CHECK(size_t(growth) <= bound + 3 * written);
            CHECK(size_t(growth) * 4 > bound); // the bound does not refuse inputs for nothing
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

// Resynchronisation cost (issue #15: time bounded by a multiple of the input's size). A damaged
// region of fake packet starts, each claiming a payload of up to the 1 + 30V bytes a packet may
// have and running to near the end of the stream, costs O(bytes x span) if each candidate's CRC
// is run over its span: quadratic in the region when V is large.
#if defined(__SANITIZE_ADDRESS__)
#define HDMC_HOSTILE_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HDMC_HOSTILE_SANITIZED 1
#endif
#endif

namespace {

#ifdef HDMC_HOSTILE_SANITIZED
constexpr size_t kResyncBytes = 32 * 1024; // several times slower: N scaled down
#else
constexpr size_t kResyncBytes = 256 * 1024;
#endif
constexpr uint32_t kResyncVertices = 40002; // a packet may claim 1 + 30V = 1.2 MB


// The best of three CPU times of creating a concealing decoder (one if a run takes over a
// second: noise no longer matters, and a quadratic parser would take minutes), and its damage.
double best_create_seconds(const std::vector<unsigned char>& s, hdmc_damage_info* damage) {
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    o.concealment = HDMC_CONCEAL_REPEAT;
    double best = 1e300;
    for (int rep = 0; rep < 3; ++rep) {
        hdmc_decoder* d = nullptr;
        double t0 = thread_seconds();
        hdmc_result r = hdmc_decoder_create_with_options(&d, s.data(), s.size(), &o);
        best = std::min(best, thread_seconds() - t0);
        REQUIRE(r == HDMC_OK);
        hdmc_decoder_damage(d, damage);
        hdmc_decoder_destroy(d);
        if (best > 1.0) break;
    }
    return best;
}

size_t varint_bytes(uint64_t v) {
    size_t n = 1;
    for (; v >= 0x80; v >>= 7)
        ++n;
    return n;
}

// The bytes fake_start appends.
size_t fake_bytes(uint32_t index) {
    return 1 + varint_bytes(index) + 3;
}

// Appends a fake packet start: an I frame of `index` whose 3-byte size varint claims as much as
// a packet may (max_payload) and fits before `total`, less what would make its own lengths end
// it where a real packet starts (real[offset]), which would hide the damage between. False
// when the claim does not take three varint bytes.
bool fake_start(std::vector<unsigned char>& s, uint32_t index, uint64_t max_payload, size_t total,
                const std::vector<bool>& real) {
    const size_t fields = s.size() + fake_bytes(index);
    uint64_t length = std::min<uint64_t>(max_payload, total - fields - 4);
    while (real[fields + length + 4])
        --length;
    hdmc::ByteWriter w(s);
    w.u8(0x00);
    w.varint(index);
    s.insert(s.end(),
             {uint8_t(length | 0x80), uint8_t((length >> 7) | 0x80), uint8_t(length >> 14)});
    return length >= (1u << 14) && length < (1u << 21);
}

} // namespace

TEST_CASE("resynchronising over fake packet starts costs time linear in their bytes") {
    const std::vector<unsigned char> clean = sample_stream(HDMC_MODE_PAPER, 200, 200, 4);
    hdmc_stream_info info;
    REQUIRE(hdmc_read_info(&info, clean.data(), clean.size()) == HDMC_OK);
    REQUIRE(info.vertex_count == kResyncVertices);
    const uint64_t max_payload = 1 + 30 * uint64_t(info.vertex_count);
    REQUIRE(max_payload > 4 * kResyncBytes);
    std::vector<size_t> starts;
    hdmc_decoder* d = nullptr;
    REQUIRE(hdmc_decoder_create(&d, clean.data(), clean.size()) == HDMC_OK);
    for (uint32_t f = 0; f < info.frame_count; ++f) {
        size_t offset = 0, size = 0;
        REQUIRE(hdmc_decoder_packet_range(d, f, &offset, &size) == HDMC_OK);
        starts.push_back(offset);
    }
    hdmc_decoder_destroy(d);
    const size_t cut = starts[1]; // after frame 0's packet (IPP: stream order is display order)
    const size_t n = size_t(info.vertex_count) * 3;
    std::vector<float> expected(n * info.frame_count);
    REQUIRE(hdmc_decode(expected.data(), expected.size(), clean.data(), clean.size()) == HDMC_OK);

    // Frame 0's packet, `bytes` of fake starts naming the last frame (not seen yet), the rest.
    auto crafted = [&](size_t bytes) {
        const size_t total = clean.size() + bytes;
        std::vector<bool> real(total + 1, false);
        for (size_t start : starts)
            real[start < cut ? start : start + bytes] = true;
        std::vector<unsigned char> s(clean.begin(), clean.begin() + ptrdiff_t(cut));
        const uint32_t index = info.frame_count - 1;
        bool fakes_ok = true;
        while (s.size() + fake_bytes(index) <= cut + bytes)
            fakes_ok &= fake_start(s, index, max_payload, total, real);
        REQUIRE(fakes_ok);
        s.resize(cut + bytes, 0xff);
        s.insert(s.end(), clean.begin() + ptrdiff_t(cut), clean.end());
        return s;
    };
    double seconds[2];
    for (int i = 0; i < 2; ++i) {
        const size_t bytes = kResyncBytes << (2 * i);
        CAPTURE(bytes);
        const std::vector<unsigned char> s = crafted(bytes);
        hdmc_damage_info damage{};
        seconds[i] = best_create_seconds(s, &damage);
        CHECK(damage.lost_frames == 0);
        CHECK(damage.resyncs == 1);
        CHECK(damage.damaged_bytes == bytes);
        // Every real packet found: the decode is the clean stream's.
        std::vector<float> all(expected.size());
        hdmc_decoder_options o;
        hdmc_decoder_options_default(&o);
        o.concealment = HDMC_CONCEAL_REPEAT;
        REQUIRE(hdmc_decode_with_options(all.data(), all.size(), s.data(), s.size(), &o) ==
                HDMC_OK);
        CHECK(std::memcmp(all.data(), expected.data(), all.size() * sizeof(float)) == 0);
    }
    MESSAGE("fake starts: ", kResyncBytes / 1024, " KB ", seconds[0], " s, ",
            4 * kResyncBytes / 1024, " KB ", seconds[1], " s");
    CHECK(seconds[1] <= 8 * std::max(seconds[0], 1e-3));
    CHECK(seconds[1] < 2.0);
}

TEST_CASE("a resync before every intact packet costs time linear in the bytes") {
    // Each frame's smallest packet is preceded by a fake start of the same index: one resync
    // per frame, each first checking a fake span of up to the rest of the stream. V is patched
    // in (an all-zero frame costs one byte for any V). A tail of junk lets the last fakes claim
    // as much as the others, and costs one resync more.
    const size_t kTail = 1 << 15;
    auto crafted = [&](uint32_t frames) {
        const std::vector<unsigned char> head =
            patched(forged_stream({}, frames), kOffsetVertices, kResyncVertices);
        const uint64_t max_payload = 1 + 30 * uint64_t(kResyncVertices);
        size_t total = head.size();
        std::vector<size_t> starts;
        for (uint32_t f = 0; f < frames; ++f) {
            total += fake_bytes(f);
            starts.push_back(total);
            total += 7 + varint_bytes(f); // type, index, size, payload, CRC
        }
        total += kTail;
        std::vector<bool> real(total + 1, false);
        for (size_t start : starts)
            real[start] = true;
        std::vector<unsigned char> s = head;
        bool fakes_ok = true;
        for (uint32_t f = 0; f < frames; ++f) {
            fakes_ok &= fake_start(s, f, max_payload, total, real);
            const std::vector<unsigned char> one = forged_stream({{HDMC_FRAME_I, f, {}}}, frames);
            s.insert(s.end(), one.end() - ptrdiff_t(7 + varint_bytes(f)), one.end());
        }
        REQUIRE(fakes_ok);
        s.resize(total, 0xff);
        return s;
    };
    const uint32_t frames = uint32_t(kResyncBytes / 16);
    double seconds[2];
    for (int i = 0; i < 2; ++i) {
        const uint32_t f = frames << (2 * i);
        CAPTURE(f);
        const std::vector<unsigned char> s = crafted(f);
        hdmc_damage_info damage{};
        seconds[i] = best_create_seconds(s, &damage);
        size_t fakes = 0;
        for (uint32_t k = 0; k < f; ++k)
            fakes += fake_bytes(k);
        CHECK(damage.lost_frames == 0);
        CHECK(damage.resyncs == f + 1);
        CHECK(damage.damaged_bytes == fakes + kTail);
    }
    MESSAGE("resync per packet: ", frames, " frames ", seconds[0], " s, ", 4 * frames, " frames ",
            seconds[1], " s");
    CHECK(seconds[1] <= 8 * std::max(seconds[0], 1e-3));
    CHECK(seconds[1] < 2.0);
}
