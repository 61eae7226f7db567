// gltf::match_vertices, which maps the points of a Draco-coded base onto the original's
// vertices for `hdmc eval`: the nearest trajectory, the lowest index of equal ones, and a search
// whose step count stays within n log n whatever the geometry (no timing: the counter the
// function reports), refusing points near no vertex and points it cannot tell apart.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "gltf_codec.h"

using namespace hdmc;

namespace {

gltf::MorphPrimitive primitive(size_t vertices, size_t targets, bool draco) {
    gltf::MorphPrimitive p;
    p.mesh = p.primitive = 0;
    p.where = draco ? "decoded" : "original";
    p.vertex_count = vertices;
    p.target_count = targets;
    p.base.assign(vertices * 3, 0.0f);
    p.targets.assign(vertices * targets * 3, 0.0f);
    p.draco_base = draco;
    return p;
}

// Decoded point i is original vertex order[i], moved by up to `noise` per coordinate (what
// Draco's quantisation does to the base, the step to the targets).
gltf::MorphPrimitive shuffled(const gltf::MorphPrimitive& a, const std::vector<uint32_t>& order,
                              float noise, std::mt19937& rng) {
    gltf::MorphPrimitive b = primitive(order.size(), a.target_count, true);
    std::uniform_real_distribution<float> u(-noise, noise);
    const size_t V = a.vertex_count, W = order.size();
    for (size_t i = 0; i < W; ++i)
        for (size_t c = 0; c < 3; ++c) {
            b.base[i * 3 + c] = a.base[order[i] * 3 + c] + u(rng);
            for (size_t t = 0; t < a.target_count; ++t)
                b.targets[(t * W + i) * 3 + c] = a.targets[(t * V + order[i]) * 3 + c] + u(rng);
        }
    if (!a.normals.empty()) {
        b.normals.resize(W * 3);
        for (size_t i = 0; i < W; ++i)
            for (size_t c = 0; c < 3; ++c)
                b.normals[i * 3 + c] = a.normals[order[i] * 3 + c];
    }
    return b;
}

std::vector<uint32_t> permutation(size_t n, std::mt19937& rng) {
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::shuffle(order.begin(), order.end(), rng);
    return order;
}

// The contract by brute force: the lowest-scoring original vertex, the lowest index of equal
// scores (the score as match_vertices documents it).
std::vector<uint32_t> brute_force(const gltf::MorphPrimitive& a, const gltf::MorphPrimitive& b) {
    const size_t V = a.vertex_count, W = b.vertex_count, T = a.target_count;
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t k = 0; k < V * 3; ++k)
        lo[k % 3] = std::min(lo[k % 3], a.base[k]), hi[k % 3] = std::max(hi[k % 3], a.base[k]);
    double diag2 = 0;
    for (int c = 0; c < 3; ++c)
        diag2 += double(hi[c] - lo[c]) * (hi[c] - lo[c]);
    const double diag = diag2 > 0 ? std::sqrt(diag2) : 1.0;
    const bool normals = a.normals.size() == V * 3 && b.normals.size() == W * 3;
    const double wn = (diag * 1e-3) * (diag * 1e-3), wt = 1e-4 / double(std::max<size_t>(T, 1));
    std::vector<uint32_t> map(W);
    for (size_t i = 0; i < W; ++i) {
        double best = INFINITY;
        for (size_t j = 0; j < V; ++j) {
            double s = 0, st = 0;
            for (size_t c = 0; c < 3; ++c) {
                const double d = double(a.base[j * 3 + c]) - b.base[i * 3 + c];
                s += d * d;
                if (!normals) continue;
                const double dn = double(a.normals[j * 3 + c]) - b.normals[i * 3 + c];
                s += wn * dn * dn;
            }
            for (size_t t = 0; t < T; ++t)
                for (size_t c = 0; c < 3; ++c) {
                    const double d = double(a.base[j * 3 + c]) + a.targets[(t * V + j) * 3 + c] -
                                     (double(b.base[i * 3 + c]) + b.targets[(t * W + i) * 3 + c]);
                    st += d * d;
                }
            s += wt * st;
            if (s < best) best = s, map[i] = uint32_t(j);
        }
    }
    return map;
}

size_t log2_ceil(size_t n) {
    size_t l = 1;
    while ((size_t(1) << l) < n)
        ++l;
    return l;
}

// The budget match_vertices reports must be the n log n it promises: a fixed number of steps per
// level of the tree and per target, for each decoded point and original vertex.
// A refused search stops at the first step past the budget.
void check_budget(const gltf::MatchStats& st, size_t W, size_t V, size_t T, bool refused = false) {
    CHECK(st.steps <= st.budget + (refused ? T + 1 : 0));
    CHECK(st.budget <= (W + V) * (16 * (log2_ceil(V) + 2) + 4 * (T + 1)));
}

std::string refusal(const gltf::MorphPrimitive& a, const gltf::MorphPrimitive& b,
                    gltf::MatchStats& st) {
    try {
        gltf::match_vertices(a, b, nullptr, &st);
    } catch (const gltf::Error& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST_CASE("match_vertices: a shuffled, slightly moved copy maps back, cheaply") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1, 1);
    const size_t V = 5000, T = 3;
    gltf::MorphPrimitive a = primitive(V, T, false);
    for (float& v : a.base)
        v = u(rng);
    for (float& v : a.targets)
        v = 0.1f * u(rng);
    std::vector<uint32_t> order = permutation(V, rng);
    gltf::MorphPrimitive b = shuffled(a, order, 1e-5f, rng);
    bool identity = true;
    gltf::MatchStats st;
    std::vector<uint32_t> map = gltf::match_vertices(a, b, &identity, &st);
    CHECK_FALSE(identity);
    CHECK(map == order);
    check_budget(st, V, V, T);
    // A mesh costs a small part of the budget: tens of steps per point, not thousands.
    CHECK(st.steps < 100 * V);
    // Without a Draco base the order is the file's.
    gltf::MorphPrimitive same = b;
    same.draco_base = false;
    std::vector<uint32_t> id = gltf::match_vertices(a, same, &identity);
    CHECK(identity);
    CHECK(id[17] == 17);
}

TEST_CASE("match_vertices: coincident vertices are told apart by normals, then trajectories, "
          "then the lowest index") {
    std::mt19937 rng(11);
    const size_t T = 2;
    // Groups of four in one base point: two differ in the normal (a hard edge), two share it and
    // differ in the targets (closed lips); a fifth is an exact copy of the fourth.
    const size_t groups = 300, per = 5, V = groups * per;
    gltf::MorphPrimitive a = primitive(V, T, false);
    a.normals.assign(V * 3, 0.0f);
    std::uniform_real_distribution<float> u(-1, 1);
    for (size_t g = 0; g < groups; ++g) {
        const float p[3] = {u(rng), u(rng), u(rng)};
        for (size_t k = 0; k < per; ++k) {
            const size_t j = g * per + k;
            for (size_t c = 0; c < 3; ++c)
                a.base[j * 3 + c] = p[c];
            a.normals[j * 3 + (k == 0 ? 0 : 1)] = 1;
            for (size_t t = 0; t < T; ++t)
                a.targets[(t * V + j) * 3 + 1] = k == 2 ? 0.2f : k >= 3 ? -0.2f : 0.0f;
        }
    }
    std::vector<uint32_t> order = permutation(V, rng);
    gltf::MorphPrimitive b = shuffled(a, order, 1e-6f, rng);
    std::vector<uint32_t> map = gltf::match_vertices(a, b);
    REQUIRE(map.size() == V);
    for (size_t i = 0; i < V; ++i) {
        // The copy (k = 4) cannot be told from vertex k = 3: both show as the lower index.
        const uint32_t want = order[i] % per == 4 ? order[i] - 1 : order[i];
        CHECK(map[i] == want);
    }
    CHECK(map == brute_force(a, b));
}

TEST_CASE("match_vertices: the nearest, lowest index of ties, as a brute force finds it") {
    std::mt19937 rng(3);
    // Integer lattices: many points equally near, in the base and in the targets (wide enough
    // that the half-cell offsets stay within the tolerance).
    for (size_t T : {size_t(0), size_t(1), size_t(4)}) {
        CAPTURE(T);
        const size_t V = 8000, W = 1000;
        gltf::MorphPrimitive a = primitive(V, T, false), b = primitive(W, T, true);
        std::uniform_int_distribution<int> cell(0, 16), step(-1, 1);
        for (float& v : a.base)
            v = float(cell(rng));
        for (float& v : a.targets)
            v = float(step(rng));
        for (float& v : b.base)
            v = float(cell(rng)) + 0.5f * float(step(rng));
        for (float& v : b.targets)
            v = float(step(rng));
        gltf::MatchStats st;
        CHECK(gltf::match_vertices(a, b, nullptr, &st) == brute_force(a, b));
        check_budget(st, W, V, T);
    }
}

TEST_CASE("match_vertices: n log n steps or a refusal on hostile geometry") {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1, 1);
    const size_t T = 2;
    struct Geometry {
        const char* name;
        size_t V;
        // Original vertex j, coordinate c of the base; the targets are random.
        float (*at)(size_t j, size_t c, float r);
        float away; // a shift in y that puts every point far from the original (0: none fits)
    };
    const Geometry shapes[] = {
        {"all in one point", 20000, [](size_t, size_t, float) { return 0.25f; }, 10},
        {"a line", 20000, [](size_t j, size_t c, float) { return c ? 0.0f : float(j) * 1e-4f; },
         10},
        {"huge coordinates", 20000,
         [](size_t, size_t, float r) { return r < 0 ? -3e38f : r * 3e38f; }, 0},
        {"1e30 apart, a few clustered", 20000,
         [](size_t j, size_t, float r) { return j < 8 ? r * 1e-3f : r * 1e30f; }, 1e31f},
        {"many duplicates", 20000,
         [](size_t j, size_t c, float) { return float((j % 3) * (c + 1)); }, 100},
        {"a thin slab", 20000, [](size_t, size_t c, float r) { return c == 2 ? r * 1e-30f : r; },
         10},
    };
    for (const Geometry& g : shapes) {
        const std::string name = g.name;
        CAPTURE(name);
        gltf::MorphPrimitive a = primitive(g.V, T, false);
        for (size_t j = 0; j < g.V; ++j)
            for (size_t c = 0; c < 3; ++c)
                a.base[j * 3 + c] = g.at(j, c, u(rng));
        for (float& v : a.targets)
            v = u(rng);
        std::vector<uint32_t> order = permutation(g.V, rng);
        gltf::MorphPrimitive b = shuffled(a, order, 0.0f, rng);
        gltf::MatchStats st;
        std::vector<uint32_t> map;
        std::string why;
        try {
            map = gltf::match_vertices(a, b, nullptr, &st);
        } catch (const gltf::Error& e) {
            why = e.what();
        }
        check_budget(st, g.V, g.V, T);
        // Far inside it: under a hundred steps a point where a mesh takes a few dozen.
        CHECK(st.steps < 100 * g.V);
        CHECK(why == "");
        // An exact copy, the targets random: each point finds its vertex, coincident or not,
        // or one of lower index that the score cannot tell from it (at 3e38 a target's delta
        // vanishes in the double the score adds it to).
        for (size_t i = 0; i < map.size(); ++i) {
            if (map[i] == order[i]) continue;
            CHECK(map[i] < order[i]);
            for (size_t t = 0; t <= T; ++t)
                for (size_t c = 0; c < 3; ++c) {
                    auto shown = [&](uint32_t j) {
                        return double(a.base[j * 3 + c]) +
                               (t ? a.targets[((t - 1) * g.V + j) * 3 + c] : 0.0f);
                    };
                    CHECK(shown(map[i]) == shown(order[i]));
                }
        }
        if (name != "huge coordinates") CHECK(map == order);
        // The same points moved off the original (far for the old grid's cells, which walked
        // ever larger cubes out to them: over a minute for 50 vertices on a line): refused, at
        // the same cost bound.
        if (g.away == 0) continue;
        gltf::MorphPrimitive off = b;
        for (size_t i = 0; i < g.V; ++i)
            off.base[i * 3 + 1] += g.away;
        gltf::MatchStats so;
        CHECK(refusal(a, off, so).find("from every original vertex") != std::string::npos);
        check_budget(so, g.V, g.V, T);
        CHECK(so.steps < 100 * log2_ceil(g.V)); // the first point ends it
    }
}

TEST_CASE("match_vertices: many copies of one vertex cost one search") {
    const size_t V = 50000, T = 3;
    gltf::MorphPrimitive a = primitive(V, T, false);
    std::fill(a.base.begin(), a.base.end(), 1.5f);
    std::fill(a.targets.begin(), a.targets.end(), -0.5f);
    gltf::MorphPrimitive b = a;
    b.draco_base = true;
    gltf::MatchStats st;
    std::vector<uint32_t> map = gltf::match_vertices(a, b, nullptr, &st);
    CHECK(std::all_of(map.begin(), map.end(), [](uint32_t j) { return j == 0; }));
    CHECK(st.steps <= T + 1);
}

TEST_CASE("match_vertices: points it cannot tell apart are refused within the budget") {
    // Originals on a sphere, decoded points jittered about its centre: every original lies
    // about as near every point, so no tree can prune; an outlier makes the radius matchable.
    std::mt19937 rng(9);
    std::normal_distribution<float> n(0, 1);
    const size_t V = 20000, T = 1;
    gltf::MorphPrimitive a = primitive(V, T, false);
    for (size_t j = 1; j < V; ++j) {
        float p[3] = {n(rng), n(rng), n(rng)};
        const float r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (size_t c = 0; c < 3; ++c)
            a.base[j * 3 + c] = p[c] / r;
    }
    a.base[0] = 100;
    gltf::MorphPrimitive b = primitive(V, T, true);
    std::uniform_real_distribution<float> u(-1e-4f, 1e-4f);
    for (float& v : b.base)
        v = u(rng);
    gltf::MatchStats st;
    CHECK(refusal(a, b, st).find("cannot be told apart") != std::string::npos);
    check_budget(st, V, V, T, true);
    CHECK(st.steps > st.budget);
}

TEST_CASE("match_vertices: bad input") {
    gltf::MorphPrimitive a = primitive(4, 1, false), b = primitive(5, 1, true);
    gltf::MatchStats st;
    a.base[4] = NAN;
    CHECK(refusal(a, b, st).find("not finite") != std::string::npos);
    gltf::MorphPrimitive none = primitive(0, 1, false);
    CHECK(refusal(none, b, st).find("no original vertex") != std::string::npos);
    gltf::MorphPrimitive other = primitive(5, 2, true);
    CHECK(refusal(a, other, st).find("targets of") != std::string::npos);
    CHECK(gltf::match_vertices(a, primitive(0, 1, true)).empty());
}
