// Best-mode cost whatever the valence (issue #15): a hub vertex, a triangle repeated many times
// or many triangles on one edge must cost what a regular mesh of as many triangles costs, in the
// encoder and in the decoder. Also: the predictor's parallelograms, restructured for that, still
// follow docs/FORMAT.md 5.8 on meshes full of repeated and non-manifold edges.

#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "hdmc.h"
#include "meshpredict.h"
#include "test_util.h"

namespace {

#if defined(__SANITIZE_ADDRESS__)
#define HDMC_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HDMC_TEST_SANITIZED 1
#endif
#endif

// Triangles per shape: 300 k as issue #15 measured, fewer under the sanitizers (several times
// slower), still enough that work quadratic in a vertex's valence or an edge's multiplicity
// would cost 10^9 steps or more and blow the ratio.
#ifdef HDMC_TEST_SANITIZED
constexpr uint32_t kTriangles = 100000;
#else
constexpr uint32_t kTriangles = 300000;
#endif
constexpr size_t kFrames = 3;

// Shapes whose neighbour mean is a poor predictor (a fan's ring, a book's pages) are kept within
// this of it, so that every shape codes indices of a few steps: the ratio then measures the
// structure, not how many bits the positions take.
constexpr double kNear = 0.001;

struct Shape {
    std::string name;
    uint32_t vertex_count = 0;
    std::vector<uint32_t> indices;
    std::vector<float> base; // rest positions, 3 per vertex
};

// w x h cells of two triangles: every vertex of valence <= 6.
Shape grid(uint32_t triangles) {
    Shape s;
    s.name = "grid";
    uint32_t w = uint32_t(std::sqrt(double(triangles) / 2.0)), h = triangles / 2 / w;
    s.vertex_count = (w + 1) * (h + 1);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            uint32_t a = y * (w + 1) + x, b = a + 1, c = a + w + 1, d = c + 1;
            s.indices.insert(s.indices.end(), {a, b, d, a, d, c});
        }
    for (uint32_t v = 0; v < s.vertex_count; ++v)
        s.base.insert(s.base.end(),
                      {float(v % (w + 1)) / float(w), float(v / (w + 1)) / float(w), 0.0f});
    return s;
}

// Vertex 0 in the middle of a ring 1 .. n + 1: one hub of valence n + 1, as an OBJ reader
// triangulates one face line of n + 2 distinct vertices.
Shape fan(uint32_t triangles) {
    Shape s;
    s.name = "fan";
    s.vertex_count = triangles + 2;
    for (uint32_t i = 1; i <= triangles; ++i)
        s.indices.insert(s.indices.end(), {0, i, i + 1});
    s.base = {0.0f, 0.0f, 0.0f};
    for (uint32_t i = 1; i < s.vertex_count; ++i) {
        double a = 6.283185307179586 * double(i) / double(s.vertex_count);
        s.base.insert(s.base.end(), {float(kNear * std::cos(a)), float(kNear * std::sin(a)), 0.0f});
    }
    return s;
}

// The face line "f 1 2 3 1 2 3 ..." triangulated as a fan: one triangle repeated a third of
// the time, degenerate ones in between (issue #15's 162 KB stream that took 4.6 s to decode).
Shape face_line(uint32_t triangles) {
    Shape s;
    s.name = "repeated face line";
    s.vertex_count = 3;
    for (uint32_t i = 1; i <= triangles; ++i)
        s.indices.insert(s.indices.end(), {0, i % 3, (i + 1) % 3});
    s.base = {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f};
    return s;
}

// Every triangle on the edge (0, 1), one new vertex each, on alternating sides.
Shape book(uint32_t triangles) {
    Shape s;
    s.name = "book";
    s.vertex_count = triangles + 2;
    for (uint32_t i = 0; i < triangles; ++i)
        if (i % 2)
            s.indices.insert(s.indices.end(), {0, 1, i + 2});
        else
            s.indices.insert(s.indices.end(), {1, 0, i + 2});
    s.base = {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f};
    for (uint32_t i = 2; i < s.vertex_count; ++i) {
        double a = 6.283185307179586 * double(i) / double(s.vertex_count);
        s.base.insert(s.base.end(), {0.5f, float(kNear * std::cos(a)), float(kNear * std::sin(a))});
    }
    return s;
}

// Two triangles across one edge, each repeated: the later vertex gets one parallelogram per
// copy, so its prediction sums as many terms as there are triangles.
Shape repeated_pair(uint32_t triangles) {
    Shape s;
    s.name = "repeated pair";
    s.vertex_count = 4;
    for (uint32_t i = 0; i < triangles / 2; ++i)
        s.indices.insert(s.indices.end(), {0, 1, 2, 1, 0, 3});
    s.base = {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.5f, 1.0f, 0.0f, 0.5f, -1.0f, 0.0f};
    return s;
}

// A smooth motion of the rest positions, the same for every shape.
std::vector<float> animate(const Shape& s) {
    std::vector<float> pos;
    pos.reserve(kFrames * s.base.size());
    for (size_t f = 0; f < kFrames; ++f)
        for (size_t v = 0; v < s.vertex_count; ++v) {
            const float* p = &s.base[v * 3];
            float t = 0.002f * float(f);
            pos.insert(pos.end(), {p[0] + t * std::sin(2.0f * p[1] + 0.3f),
                                   p[1] + t * std::cos(3.0f * p[0]), p[2] + t * p[0] * p[1]});
        }
    return pos;
}

// Seconds of CPU time of this thread (the codec runs on the caller's thread), which other
// processes on a shared machine disturb less than wall time.
double cpu_seconds() {
#ifdef CLOCK_THREAD_CPUTIME_ID
    timespec t;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) == 0)
        return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
#endif
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// The best of up to three encode + decode times of the shape in best mode with the default
// options, stopping early at one within limit; checks that every decode equals the encoder's
// reconstruction, and the decoded triangles.
double best_time(const Shape& s, double limit = 0.0) {
    std::vector<float> pos = animate(s);
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    REQUIRE(o.mode == HDMC_MODE_BEST);
    const size_t T = s.indices.size() / 3;
    std::vector<uint8_t> stream(hdmc_encode_bound(s.vertex_count, kFrames, T));
    std::vector<float> recon(pos.size()), decoded(pos.size());
    double best = 1e300;
    for (int rep = 0; rep < 3 && !(best <= limit); ++rep) {
        std::fill(decoded.begin(), decoded.end(), -1.0f);
        size_t written = 0;
        double t0 = cpu_seconds();
        hdmc_result e =
            hdmc_encode(stream.data(), stream.size(), &written, pos.data(), s.vertex_count, kFrames,
                        s.indices.data(), T, &o, recon.data(), nullptr);
        hdmc_result d =
            e == HDMC_OK ? hdmc_decode(decoded.data(), decoded.size(), stream.data(), written) : e;
        best = std::min(best, cpu_seconds() - t0);
        REQUIRE(e == HDMC_OK);
        REQUIRE(d == HDMC_OK);
        CHECK(std::memcmp(decoded.data(), recon.data(), recon.size() * sizeof(float)) == 0);
        if (rep == 0) {
            std::vector<uint32_t> back(s.indices.size());
            REQUIRE(hdmc_decode_connectivity(back.data(), back.size(), stream.data(), written) ==
                    HDMC_OK);
            CHECK(same_triangles(back, s.indices));
            MESSAGE(s.name << ": V " << s.vertex_count << ", T " << T << ", " << written
                           << " bytes");
        }
    }
    return best;
}

// docs/FORMAT.md 5.8 read literally (a scan per entry, quadratic): the parallelograms of every
// rank, as ranks, in list order.
std::vector<std::vector<uint32_t>> reference_parallelograms(const std::vector<uint32_t>& tri,
                                                            const std::vector<uint32_t>& order) {
    std::vector<uint32_t> rank(order.size());
    for (uint32_t r = 0; r < order.size(); ++r)
        rank[order[r]] = r;
    std::vector<std::tuple<uint32_t, uint32_t, uint32_t>> entries; // (x, y, w), x < y
    for (size_t t = 0; t + 2 < tri.size(); t += 3) {
        const uint32_t* v = &tri[t];
        if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) continue;
        for (int e = 0; e < 3; ++e) {
            uint32_t a = v[e], b = v[(e + 1) % 3];
            entries.emplace_back(std::min(a, b), std::max(a, b), v[(e + 2) % 3]);
        }
    }
    std::sort(entries.begin(), entries.end());
    std::vector<std::vector<uint32_t>> para(order.size());
    for (const auto& [x, y, v] : entries) {
        uint32_t r = rank[v];
        if (rank[x] >= r || rank[y] >= r) continue;
        for (const auto& [x2, y2, w] : entries)
            if (x2 == x && y2 == y && w != v && rank[w] < r) {
                para[r].insert(para[r].end(), {rank[x], rank[y], rank[w]});
                break;
            }
    }
    return para;
}

} // namespace

TEST_CASE("best mode: parallelograms follow FORMAT 5.8 on repeated and non-manifold edges") {
    std::mt19937 rng(15);
    for (int trial = 0; trial < 200; ++trial) {
        CAPTURE(trial);
        // Few vertices, many triangles: edges shared by several triangles, triangles repeated,
        // degenerate ones, and (sometimes) vertices no triangle references.
        uint32_t V = 3 + rng() % 12;
        size_t T = 1 + rng() % 60;
        std::vector<uint32_t> tri;
        for (size_t t = 0; t < T; ++t) {
            if (t && rng() % 4 == 0) { // a copy of an earlier triangle, maybe rotated
                size_t u = rng() % t;
                int rot = int(rng() % 3);
                for (int i = 0; i < 3; ++i)
                    tri.push_back(tri[u * 3 + (i + rot) % 3]);
            } else {
                for (int i = 0; i < 3; ++i)
                    tri.push_back(rng() % (V - (trial % 3 == 0)));
            }
        }
        hdmc::MeshPredictor m;
        hdmc::build_mesh_predictor(m, tri.data(), T, V);
        std::vector<std::vector<uint32_t>> expected = reference_parallelograms(tri, m.order);
        REQUIRE(m.para_start.size() == V + 1);
        for (uint32_t r = 0; r < V; ++r) {
            CAPTURE(r);
            std::vector<uint32_t> got(m.para.begin() + 3 * size_t(m.para_start[r]),
                                      m.para.begin() + 3 * size_t(m.para_start[r + 1]));
            CHECK(got == expected[r]);
        }
    }
}

TEST_CASE("best mode: a hub vertex or repeated triangles cost what a regular mesh costs") {
    const double regular = best_time(grid(kTriangles));
    MESSAGE("grid: " << regular << " s CPU (best of 3, encode + decode, " << kFrames << " frames)");
    for (const Shape& s :
         {fan(kTriangles), face_line(kTriangles), book(kTriangles), repeated_pair(kTriangles)}) {
        double t = best_time(s, 3.0 * regular);
        MESSAGE(s.name << ": " << t << " s, " << t / regular << " x the grid");
        CHECK(t <= 3.0 * regular);
    }
}
