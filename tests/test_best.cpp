// Mode 1 (best): connectivity-guided neighbour prediction (lib/meshpredict.h, docs/FORMAT.md
// "Mode 1 (best): neighbour prediction"): BFS order, closed-loop identity, error bound,
// determinism, hostile input, and the frozen version-2 golden streams.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "bitstream.h"
#include "contexts.h"
#include "format.h"
#include "hdmc.h"
#include "meshpredict.h"
#include "rangecoder.h"
#include "test_util.h"

using namespace hdmc;

namespace {

void put_u32(std::vector<uint8_t>& s, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i)
        s[at + i] = uint8_t(v >> (8 * i));
}

// Encodes pos with o into stream and decodes it, checking that the decoder outputs the
// encoder's reconstruction bit for bit. Returns the largest coordinate error in units of each
// frame's step (B frames with context coding: step * 2^(b_step_code / 4)), the final rounding
// to float excluded.
double round_trip(std::vector<uint8_t>& stream, std::vector<hdmc_frame_info>& info,
                  const std::vector<float>& pos, const std::vector<uint32_t>& idx, size_t frames,
                  const hdmc_encode_options& o) {
    size_t v = pos.size() / 3 / frames;
    std::vector<float> recon(pos.size());
    info.assign(frames, hdmc_frame_info());
    REQUIRE(encode(stream, pos, idx, v, frames, o, recon.data(), info.data()) == HDMC_OK);
    std::vector<float> decoded(pos.size(), -1.0f);
    REQUIRE(hdmc_decode(decoded.data(), decoded.size(), stream.data(), stream.size()) == HDMC_OK);
    CHECK(std::memcmp(decoded.data(), recon.data(), recon.size() * sizeof(float)) == 0);
    double worst = 0;
    for (size_t i = 0; i < pos.size(); ++i) {
        double frame_step =
            info[i / (v * 3)].type == HDMC_FRAME_B && (o.best_tools & HDMC_TOOL_CONTEXTS)
                ? o.step * hdmc::format::kStepScale[o.b_step_code]
                : o.step;
        worst = std::max(worst, (std::fabs(double(decoded[i]) - double(pos[i])) -
                                 std::ldexp(std::fabs(double(decoded[i])), -24)) /
                                    frame_step);
    }
    return worst;
}

} // namespace

TEST_CASE("best mode: BFS order and neighbour lists of a hand-made mesh") {
    // Two components and an unreferenced vertex (0), a degenerate triangle and a duplicate.
    //   component {1,3,5}: triangle (1,5,3)
    //   component {2,4,6,7,8}: (4,2,6), (2,7,6), (6,7,8), degenerate (4,4,2), duplicate (6,2,4)
    const std::vector<uint32_t> tri = {1, 5, 3, 4, 2, 6, 2, 7, 6, 6, 7, 8, 4, 4, 2, 6, 2, 4};
    MeshPredictor m;
    build_mesh_predictor(m, tri.data(), tri.size() / 3, 9);
    // Seed 1 (smallest referenced): 1, then its neighbours 3, 5. Seed 2: 2, then 4, 6, 7
    // (ascending); 4 adds nothing; 6 adds 8; then the unreferenced 0.
    const std::vector<uint32_t> expected = {1, 3, 5, 2, 4, 6, 7, 8, 0};
    CHECK(m.order == expected);
    const std::vector<std::vector<uint32_t>> before = {{},     {1},    {1, 3}, {}, {2},
                                                       {2, 4}, {2, 6}, {6, 7}, {}};
    REQUIRE(m.start.size() == 10);
    for (uint32_t r = 0; r < 9; ++r) {
        CAPTURE(r);
        std::vector<uint32_t> got;
        for (uint32_t i = m.start[r]; i < m.start[r + 1]; ++i)
            got.push_back(m.order[m.before_rank[i]]);
        CHECK(got == before[r]);
    }

    // Prediction: x indices all 2 at step 0.5 (x^ = 1 per vertex on top of the mean).
    std::vector<int64_t> q(27, 0);
    for (uint32_t r = 0; r < 9; ++r)
        q[r] = 2;
    q[9 + 0] = -3; // y of rank 0 (vertex 1)
    std::vector<double> res(27, -99.0);
    mesh_inverse(m, res.data(), q.data(), 0.5);
    CHECK(res[1] == 1.0);      // no earlier neighbour
    CHECK(res[3] == 2.0);      // res[1] + 1
    CHECK(res[5] == 2.5);      // (1 + 2) / 2 + 1
    CHECK(res[2] == 1.0);      // new component
    CHECK(res[4] == 2.0);      // res[2] + 1
    CHECK(res[6] == 2.5);      // (res[2] + res[4]) / 2 + 1
    CHECK(res[7] == 2.75);     // (res[2] + res[6]) / 2 + 1
    CHECK(res[8] == 3.625);    // (res[6] + res[7]) / 2 + 1
    CHECK(res[0] == 1.0);      // unreferenced: predicted by 0
    CHECK(res[9 + 1] == -1.5); // y of vertex 1
    CHECK(res[9 + 3] == -1.5); // predicted from vertex 1, index 0
    CHECK(res[9 + 5] == -1.5);
    CHECK(res[9 + 2] == 0.0);
    CHECK(res[18 + 8] == 0.0);

    // Forward in closed loop gives back indices that mesh_inverse turns into the same residual.
    std::vector<double> input(27), scratch(27), back(27);
    for (size_t i = 0; i < 27; ++i)
        input[i] = std::sin(double(i) * 1.7) * 3.0;
    std::vector<int64_t> qf(27);
    REQUIRE(mesh_forward(m, qf.data(), input.data(), 0.25, 0.3, scratch.data()));
    mesh_inverse(m, back.data(), qf.data(), 0.25);
    CHECK(std::memcmp(back.data(), scratch.data(), sizeof(double) * 27) == 0);
    for (size_t i = 0; i < 27; ++i)
        CHECK(std::fabs(back[i] - input[i]) <= (0.5 + 0.3) * 0.25);
}

TEST_CASE("best mode: encoder reconstruction equals decoder output for every structure") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 23;
    make_sample(pos, idx, 10, 12, frames);
    size_t v = pos.size() / 3 / frames;
    const double step = 0.002;
    for (const Config& c : all_configs()) {
        CAPTURE(std::string(c.name));
        hdmc_encode_options o = options_for(c, step, HDMC_MODE_BEST);
        std::vector<uint8_t> stream;
        std::vector<hdmc_frame_info> info;
        // No transform: every coordinate's error is one quantization error, at most
        // (0.5 + deadzone) times the frame's step.
        CHECK(round_trip(stream, info, pos, idx, frames, o) <= (0.5 + o.deadzone) * (1 + 1e-9));

        hdmc_stream_info si;
        REQUIRE(hdmc_read_info(&si, stream.data(), stream.size()) == HDMC_OK);
        CHECK(si.version == 3);
        CHECK(si.mode == HDMC_MODE_BEST);
        CHECK(si.structure == c.structure);
        std::vector<uint32_t> tri(idx.size());
        REQUIRE(hdmc_decode_connectivity(tri.data(), tri.size(), stream.data(), stream.size()) ==
                HDMC_OK);
        CHECK(same_triangles(tri, idx));

        // The decoder reports the same per-frame facts as the encoder.
        hdmc_decoder* d = nullptr;
        REQUIRE(hdmc_decoder_create(&d, stream.data(), stream.size()) == HDMC_OK);
        std::vector<float> frame(v * 3);
        for (uint32_t f = 0; f < frames; ++f) {
            REQUIRE(hdmc_decoder_decode_frame(d, f, frame.data(), frame.size()) == HDMC_OK);
            hdmc_frame_info fi;
            REQUIRE(hdmc_decoder_frame_info(d, f, &fi) == HDMC_OK);
            CHECK(fi.payload_bytes == info[f].payload_bytes);
            CHECK(fi.golomb_k == info[f].golomb_k);
            CHECK(fi.nonzero_count == info[f].nonzero_count);
        }
        hdmc_decoder_destroy(d);
    }
}

TEST_CASE("best mode: decoder gives the same frames in any request order") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 31;
    make_sample(pos, idx, 8, 10, frames);
    size_t v = pos.size() / 3 / frames;
    std::mt19937 rng(12);
    for (const Config& c : all_configs()) {
        CAPTURE(std::string(c.name));
        std::vector<uint8_t> stream;
        std::vector<float> recon(pos.size());
        REQUIRE(encode(stream, pos, idx, v, frames, options_for(c, 0.003, HDMC_MODE_BEST),
                       recon.data(), nullptr) == HDMC_OK);
        hdmc_decoder* d = nullptr;
        REQUIRE(hdmc_decoder_create(&d, stream.data(), stream.size()) == HDMC_OK);
        std::vector<float> frame(v * 3);
        std::vector<uint32_t> order(frames);
        for (uint32_t i = 0; i < frames; ++i)
            order[i] = i;
        for (int pass = 0; pass < 3; ++pass) {
            std::shuffle(order.begin(), order.end(), rng);
            for (uint32_t f : order) {
                REQUIRE(hdmc_decoder_decode_frame(d, f, frame.data(), frame.size()) == HDMC_OK);
                CHECK(std::memcmp(frame.data(), recon.data() + size_t(f) * v * 3,
                                  frame.size() * sizeof(float)) == 0);
            }
        }
        hdmc_decoder_destroy(d);
    }
}

TEST_CASE("best mode: encoding is deterministic and beats paper mode on the sample") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 20;
    make_sample(pos, idx, 16, 24, frames);
    size_t v = pos.size() / 3 / frames;
    hdmc_encode_options o = options_for({"ipp", HDMC_STRUCTURE_IPP}, 0.002, HDMC_MODE_BEST);
    std::vector<uint8_t> a, b, paper;
    REQUIRE(encode(a, pos, idx, v, frames, o, nullptr, nullptr) == HDMC_OK);
    REQUIRE(encode(b, pos, idx, v, frames, o, nullptr, nullptr) == HDMC_OK);
    CHECK(a == b);
    o.mode = HDMC_MODE_PAPER;
    REQUIRE(encode(paper, pos, idx, v, frames, o, nullptr, nullptr) == HDMC_OK);
    CHECK(paper[4] == 4); // paper mode writes version 4 (version 1 only on request)
    CHECK(a[4] == 3);
    CHECK(a[5] == format::kModeBest);
    MESSAGE("sample 16x24, 20 frames, step 0.002: paper " << paper.size() << " B, best " << a.size()
                                                          << " B");
}

TEST_CASE("best mode: encoder refuses streams without connectivity") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    make_sample(pos, idx, 4, 5, 2);
    size_t v = pos.size() / 6;
    hdmc_encode_options o = options_for({"ipp", HDMC_STRUCTURE_IPP}, 0.01, HDMC_MODE_BEST);
    std::vector<uint8_t> stream;
    std::vector<uint32_t> none;
    CHECK(encode(stream, pos, none, v, 2, o, nullptr, nullptr) == HDMC_ERROR_INVALID_ARGUMENT);
    // Paper mode without connectivity stays fine.
    o.mode = HDMC_MODE_PAPER;
    CHECK(encode(stream, pos, none, v, 2, o, nullptr, nullptr) == HDMC_OK);
}

TEST_CASE("best mode: header checks of version and mode") {
    std::vector<uint8_t> stream =
        small_stream(options_for({"ipp", HDMC_STRUCTURE_IPP}, 0.01, HDMC_MODE_BEST));
    hdmc_stream_info info;
    REQUIRE(hdmc_read_info(&info, stream.data(), stream.size()) == HDMC_OK);
    std::vector<uint8_t> s = stream;
    s[4] = 1; // mode 1 in a version-1 header
    refresh_checksums(s);
    CHECK(hdmc_read_info(&info, s.data(), s.size()) == HDMC_ERROR_CORRUPT);
    s = stream;
    s[5] = 2; // unknown mode
    refresh_checksums(s);
    CHECK(hdmc_read_info(&info, s.data(), s.size()) == HDMC_ERROR_CORRUPT);
    s = stream;
    put_u32(s, 16, 0); // best mode without triangles
    refresh_checksums(s);
    CHECK(hdmc_read_info(&info, s.data(), s.size()) == HDMC_ERROR_CORRUPT);
    s = stream;
    REQUIRE(s[4] == 3);
    REQUIRE((s[7] & format::kFlagContextCoding) != 0);
    s[4] = 2; // the context-coding flag is not a version-2 flag
    refresh_checksums(s);
    CHECK(hdmc_read_info(&info, s.data(), s.size()) == HDMC_ERROR_CORRUPT);
    s = stream;
    s[4] = HDMC_FORMAT_VERSION + 1;
    CHECK(hdmc_read_info(&info, s.data(), s.size()) == HDMC_ERROR_UNSUPPORTED_VERSION);
    // A paper-mode stream relabelled version 2 is still a valid stream.
    hdmc_encode_options po;
    hdmc_encode_options_default(&po);
    po.step = 0.01;
    po.mode = HDMC_MODE_PAPER;
    std::vector<uint8_t> paper = small_stream(po);
    paper[4] = 2;
    refresh_checksums(paper);
    CHECK(hdmc_read_info(&info, paper.data(), paper.size()) == HDMC_OK);
}

TEST_CASE("best mode: decoder rejects every truncation") {
    for (const Config& c : all_configs()) {
        CAPTURE(std::string(c.name));
        std::vector<uint8_t> stream = small_stream(options_for(c, 0.01, HDMC_MODE_BEST));
        for (size_t len = 0; len < stream.size(); ++len) {
            std::vector<uint8_t> cut(stream.begin(), stream.begin() + len);
            hdmc_stream_info info;
            hdmc_result r = hdmc_read_info(&info, cut.empty() ? nullptr : cut.data(), cut.size());
            CAPTURE(len);
            CHECK((r == HDMC_ERROR_TRUNCATED || r == HDMC_ERROR_CHECKSUM));
        }
        std::vector<uint8_t> longer = stream;
        longer.push_back(0);
        hdmc_stream_info info;
        CHECK(hdmc_read_info(&info, longer.data(), longer.size()) == HDMC_ERROR_TRAILING_DATA);
    }
}

TEST_CASE("best mode: decoder survives random corruptions, with and without concealment") {
    std::mt19937 rng(4242);
    std::vector<std::vector<uint8_t>> streams;
    for (const Config& c : all_configs())
        streams.push_back(small_stream(options_for(c, 0.01, HDMC_MODE_BEST)));
    int accepted = 0, rejected = 0;
    for (int trial = 0; trial < 6000; ++trial) {
        std::vector<uint8_t> s = streams[trial % streams.size()];
        damage_bytes(s, rng);
        if (trial % 2) refresh_checksums(s);
        std::vector<uint8_t> exact(s);
        std::vector<float> out(20000);
        hdmc_result r = hdmc_decode(out.data(), out.size(), exact.data(), exact.size());
        if (r == HDMC_OK) {
            ++accepted;
        } else {
            ++rejected;
            CHECK(r < 0);
        }
        if (trial % 3 == 0) {
            hdmc_decoder_options o;
            hdmc_decoder_options_default(&o);
            o.concealment = HDMC_CONCEAL_EXTRAPOLATE;
            hdmc_decoder* d = nullptr;
            if (hdmc_decoder_create_with_options(&d, exact.data(), exact.size(), &o) == HDMC_OK) {
                const hdmc_stream_info* si = hdmc_decoder_info(d);
                std::vector<float> frame(size_t(si->vertex_count) * 3);
                if (frame.size() <= 20000)
                    for (uint32_t f = 0; f < si->frame_count; ++f)
                        CHECK(hdmc_decoder_decode_frame(d, f, frame.data(), frame.size()) <= 0);
                hdmc_decoder_destroy(d);
            }
        }
    }
    CHECK(rejected > 3000);
    MESSAGE("best-mode corrupted streams accepted: " << accepted << ", rejected: " << rejected);
}

TEST_CASE("best mode: a lost frame is concealed and later frames drift, not fail") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 12;
    make_sample(pos, idx, 6, 8, frames);
    size_t v = pos.size() / 3 / frames;
    std::vector<uint8_t> stream;
    std::vector<float> recon(pos.size());
    REQUIRE(encode(stream, pos, idx, v, frames,
                   options_for({"ipp", HDMC_STRUCTURE_IPP}, 0.005, HDMC_MODE_BEST), recon.data(),
                   nullptr) == HDMC_OK);
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    o.concealment = HDMC_CONCEAL_REPEAT;
    uint32_t lost = 5;
    o.lost_frames = &lost;
    o.lost_frame_count = 1;
    hdmc_decoder* d = nullptr;
    REQUIRE(hdmc_decoder_create_with_options(&d, stream.data(), stream.size(), &o) == HDMC_OK);
    std::vector<float> frame(v * 3);
    for (uint32_t f = 0; f < frames; ++f) {
        CAPTURE(f);
        REQUIRE(hdmc_decoder_decode_frame(d, f, frame.data(), frame.size()) == HDMC_OK);
        hdmc_frame_status st;
        REQUIRE(hdmc_decoder_frame_status(d, f, &st) == HDMC_OK);
        if (f < lost) {
            CHECK(st == HDMC_FRAME_EXACT);
            CHECK(std::memcmp(frame.data(), recon.data() + f * v * 3, v * 3 * sizeof(float)) == 0);
        } else {
            CHECK(st == (f == lost ? HDMC_FRAME_CONCEALED : HDMC_FRAME_DRIFTED));
        }
    }
    hdmc_decoder_destroy(d);
}

// Golden streams freeze format version 2 (mode 1): the encoder must reproduce them byte for
// byte, and they must keep decoding. Regenerate (only on a deliberate format change) with
// HDMC_UPDATE_GOLDEN=1.
TEST_CASE("best mode: encoder reproduces the version-2 and version-3 golden streams") {
    for (uint32_t version : {2u, 3u})
        for (const Config& c : all_configs()) {
            std::string name = c.name;
            if (name != "ipp" && name != "ibp3" && name != "hmocc" && name != "ltr4") continue;
            CAPTURE(name);
            CAPTURE(version);
            hdmc_encode_options o = options_for(c, 0.01, HDMC_MODE_BEST);
            // Written with plain rounding; the deadzone changes only the encoder's choices.
            o.deadzone = 0;
            // Version 2 is best mode without the tools version 3 added.
            if (version == 2) o.best_tools = 0;
            std::vector<uint8_t> stream = small_stream(o);
            std::vector<uint8_t> golden =
                golden_stream("v" + std::to_string(version) + "-best-" + name, stream);
            CHECK(golden == stream);
            hdmc_stream_info info;
            REQUIRE(hdmc_read_info(&info, golden.data(), golden.size()) == HDMC_OK);
            CHECK(info.version == version);
            CHECK(info.mode == HDMC_MODE_BEST);
            CHECK(info.best_tools == o.best_tools);
            std::vector<float> out(size_t(info.vertex_count) * 3 * info.frame_count);
            CHECK(hdmc_decode(out.data(), out.size(), golden.data(), golden.size()) == HDMC_OK);
        }
}

TEST_CASE("best mode: the deadzone trades a bounded error for fewer bits") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 12;
    make_sample(pos, idx, 10, 12, frames);
    size_t v = pos.size() / 3 / frames;
    const double step = 0.002;
    size_t bytes[2];
    double worst[2];
    const double deadzones[2] = {0.0, 0.4};
    for (int d = 0; d < 2; ++d) {
        CAPTURE(deadzones[d]);
        hdmc_encode_options o;
        hdmc_encode_options_default(&o);
        o.step = step;
        o.structure = HDMC_STRUCTURE_IPP;
        o.deadzone = deadzones[d];
        std::vector<uint8_t> stream;
        std::vector<hdmc_frame_info> info;
        worst[d] = round_trip(stream, info, pos, idx, frames, o);
        bytes[d] = stream.size();
    }
    CHECK(worst[0] <= 0.5 * (1 + 1e-9));
    CHECK(worst[1] > 0.5);
    CHECK(worst[1] <= 0.9 * (1 + 1e-9));
    CHECK(bytes[1] < bytes[0]);

    // Out of range, and paper mode ignores it.
    std::vector<uint8_t> stream, paper[2];
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    o.step = step;
    for (double bad : {-0.01, 0.51, std::nan("")}) {
        o.deadzone = bad;
        CHECK(encode(stream, pos, idx, v, frames, o, nullptr, nullptr) ==
              HDMC_ERROR_INVALID_ARGUMENT);
    }
    o.mode = HDMC_MODE_PAPER;
    for (int d = 0; d < 2; ++d) {
        o.deadzone = deadzones[d];
        REQUIRE(encode(paper[d], pos, idx, v, frames, o, nullptr, nullptr) == HDMC_OK);
    }
    CHECK(paper[0] == paper[1]);
}

TEST_CASE("best mode: parallelograms and the blended predictor") {
    // A grid of n x n vertices, two triangles per cell.
    const uint32_t n = 12, V = n * n;
    std::vector<uint32_t> tri;
    for (uint32_t y = 0; y + 1 < n; ++y)
        for (uint32_t x = 0; x + 1 < n; ++x) {
            uint32_t a = y * n + x, b = a + 1, c = a + n, d = c + 1;
            tri.insert(tri.end(), {a, b, d, a, d, c});
        }
    MeshPredictor m;
    build_mesh_predictor(m, tri.data(), tri.size() / 3, V);
    // Every parallelogram (a, b, c) of rank r: all visited earlier, a-b an edge of a triangle
    // with the vertex, a-b-c another triangle.
    std::vector<uint32_t> rank(V);
    for (uint32_t r = 0; r < V; ++r)
        rank[m.order[r]] = r;
    size_t with = 0;
    for (uint32_t r = 0; r < V; ++r) {
        for (uint32_t i = m.para_start[r]; i < m.para_start[r + 1]; ++i) {
            const uint32_t* t = &m.para[3 * i];
            CHECK(t[0] < r);
            CHECK(t[1] < r);
            CHECK(t[2] < r);
        }
        with += m.para_start[r + 1] > m.para_start[r];
    }
    CHECK(with > V / 2);

    // A residual linear in the grid position (a rotation's displacement, locally) is predicted
    // exactly by parallelograms; the blend learns that from the first vertices and then needs
    // almost no non-zero index, while the neighbour mean keeps paying for the slope.
    std::vector<double> input(3 * V), scratch(3 * V), back(3 * V);
    for (uint32_t v = 0; v < V; ++v)
        for (uint32_t a = 0; a < 3; ++a)
            input[a * V + v] = 0.3 * double(v % n) - 0.7 * double(v / n) + 0.1 * a;
    size_t nonzero[2] = {0, 0};
    for (int blend = 0; blend < 2; ++blend) {
        m.blend = blend != 0;
        std::vector<int64_t> q(3 * V);
        REQUIRE(mesh_forward(m, q.data(), input.data(), 0.01, 0.0, scratch.data()));
        mesh_inverse(m, back.data(), q.data(), 0.01);
        CHECK(std::memcmp(back.data(), scratch.data(), sizeof(double) * 3 * V) == 0);
        for (int64_t x : q)
            nonzero[blend] += x != 0;
    }
    MESSAGE("non-zero indices on a linear field: mean " << nonzero[0] << ", blend " << nonzero[1]);
    CHECK(nonzero[1] * 2 < nonzero[0]);
}

TEST_CASE("best mode: every subset of the best-mode tools round-trips bit-exactly") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 17;
    make_sample(pos, idx, 8, 10, frames);
    for (uint32_t tools = 0; tools <= HDMC_BEST_TOOLS_ALL; ++tools)
        for (hdmc_structure s : {HDMC_STRUCTURE_IPP, HDMC_STRUCTURE_IBP, HDMC_STRUCTURE_LTR}) {
            CAPTURE(tools);
            CAPTURE(int(s));
            hdmc_encode_options o;
            hdmc_encode_options_default(&o);
            o.mode = HDMC_MODE_BEST;
            o.structure = s;
            o.best_tools = tools;
            o.step = 0.0005;
            std::vector<uint8_t> stream;
            std::vector<hdmc_frame_info> info;
            CHECK(round_trip(stream, info, pos, idx, frames, o) <= (0.5 + o.deadzone) * (1 + 1e-9));
            hdmc_stream_info si;
            REQUIRE(hdmc_read_info(&si, stream.data(), stream.size()) == HDMC_OK);
            CHECK(si.version == (tools ? 3u : 2u));
            CHECK(si.best_tools == tools);
        }
}

TEST_CASE("best mode: context coding round-trips escapes, rescaled models and long lists") {
    // The decoder has its own models and neighbour sums (lib/contexts.cpp): check them against
    // the encoder where the streams of real meshes rarely go. An 80 x 80 grid: 19200 indices of
    // magnitude >= 24 put 17 symbols each into few unary models, past the rescaling limit; a
    // hub vertex has far more earlier neighbours than MeshPredictor::kPadded.
    const uint32_t side = 80, V = side * side + 1;
    std::vector<uint32_t> tri;
    for (uint32_t y = 0; y + 1 < side; ++y)
        for (uint32_t x = 0; x + 1 < side; ++x) {
            uint32_t v = y * side + x;
            tri.insert(tri.end(), {v, v + 1, v + side, v + 1, v + side + 1, v + side});
        }
    // The hub joins the anti-diagonal x + y = 40, which the breadth-first order has queued
    // before the hub, so that it is visited after all of them.
    for (uint32_t x = 0; x < 40; ++x)
        tri.insert(tri.end(), {V - 1, (40 - x) * side + x, (39 - x) * side + x + 1});
    MeshPredictor m;
    build_mesh_predictor(m, tri.data(), tri.size() / 3, V);
    uint32_t most = 0;
    for (uint32_t r = 0; r < V; ++r)
        most = std::max(most, m.start[r + 1] - m.start[r]);
    REQUIRE(most > 30);
    std::mt19937_64 rng(7);
    for (int pattern = 0; pattern < 3; ++pattern) {
        CAPTURE(pattern);
        std::vector<int64_t> q(size_t(V) * 3);
        for (int64_t& x : q) {
            uint64_t u = rng();
            x = pattern == 0   ? int64_t(24 + u % 8)                          // escapes everywhere
                : pattern == 1 ? int64_t(u % 5) - 2                           // small, both signs
                               : (u % 64 ? 0 : int64_t(u >> 40) - (1 << 23)); // rare and huge
            if (pattern == 0 && (u >> 32) % 2) x = -x;
        }
        std::vector<uint8_t> bytes;
        RangeEncoder enc(bytes);
        uint64_t coded = encode_context_indices(enc, q.data(), m);
        enc.finish();
        RangeDecoder dec(bytes.data(), bytes.size());
        std::vector<int64_t> back(q.size(), 99);
        uint64_t decoded = 0;
        uint64_t nonzero = 0;
        REQUIRE(decode_context_indices(dec, back.data(), m, &decoded, &nonzero));
        CHECK(nonzero ==
              size_t(std::count_if(q.begin(), q.end(), [](int64_t x) { return x != 0; })));
        CHECK(back == q);
        CHECK(decoded == coded);
        CHECK(dec.consistent());
    }
}
