#include "meshpredict.h"

#include <algorithm>
#include <cassert>

#include "quantizer.h"

namespace hdmc {

void build_mesh_predictor(MeshPredictor& m, const uint32_t* indices, size_t triangle_count,
                          uint32_t vertex_count) {
    assert(vertex_count >= 1);
    const uint32_t V = vertex_count;
    // Undirected edges of every triangle, self-loops (degenerate triangles) dropped, as an
    // adjacency list in CSR form; each list is then sorted and made unique.
    std::vector<uint32_t> degree(size_t(V) + 1, 0);
    for (size_t t = 0; t < triangle_count; ++t)
        for (int e = 0; e < 3; ++e) {
            uint32_t a = indices[t * 3 + e], b = indices[t * 3 + (e + 1) % 3];
            if (a == b) continue;
            ++degree[a];
            ++degree[b];
        }
    std::vector<size_t> first(size_t(V) + 1, 0);
    for (uint32_t v = 0; v < V; ++v)
        first[v + 1] = first[v] + degree[v];
    std::vector<uint32_t> adj(first[V]);
    std::vector<size_t> fill(first.begin(), first.end() - 1);
    for (size_t t = 0; t < triangle_count; ++t)
        for (int e = 0; e < 3; ++e) {
            uint32_t a = indices[t * 3 + e], b = indices[t * 3 + (e + 1) % 3];
            if (a == b) continue;
            adj[fill[a]++] = b;
            adj[fill[b]++] = a;
        }
    std::vector<size_t> end(V);
    for (uint32_t v = 0; v < V; ++v) {
        auto b = adj.begin() + ptrdiff_t(first[v]), e = adj.begin() + ptrdiff_t(first[v + 1]);
        std::sort(b, e);
        end[v] = size_t(std::unique(b, e) - adj.begin());
    }
    degree.clear();
    degree.shrink_to_fit();

    // Breadth-first order: the smallest-index unvisited referenced vertex seeds each component;
    // a visited vertex enqueues its unvisited neighbours in ascending index order. Vertices no
    // triangle references (empty adjacency) follow, in index order.
    m.vertex_count = V;
    m.order.clear();
    m.order.reserve(V);
    std::vector<uint32_t> rank(V, UINT32_MAX);
    for (uint32_t seed = 0; seed < V; ++seed) {
        if (rank[seed] != UINT32_MAX || first[seed] == end[seed]) continue;
        size_t head = m.order.size();
        rank[seed] = uint32_t(m.order.size());
        m.order.push_back(seed);
        while (head < m.order.size()) {
            uint32_t v = m.order[head++];
            for (size_t i = first[v]; i < end[v]; ++i) {
                uint32_t w = adj[i];
                if (rank[w] != UINT32_MAX) continue;
                rank[w] = uint32_t(m.order.size());
                m.order.push_back(w);
            }
        }
    }
    for (uint32_t v = 0; v < V; ++v)
        if (rank[v] == UINT32_MAX) {
            rank[v] = uint32_t(m.order.size());
            m.order.push_back(v);
        }
    assert(m.order.size() == V);

    // Per rank, the neighbours visited before it, ascending vertex index (the summation order).
    m.start.assign(size_t(V) + 1, 0);
    size_t total = 0;
    for (uint32_t r = 0; r < V; ++r) {
        uint32_t v = m.order[r];
        for (size_t i = first[v]; i < end[v]; ++i)
            total += rank[adj[i]] < r;
    }
    m.before.resize(total);
    m.before_rank.resize(total);
    size_t k = 0;
    for (uint32_t r = 0; r < V; ++r) {
        m.start[r] = uint32_t(k);
        uint32_t v = m.order[r];
        for (size_t i = first[v]; i < end[v]; ++i)
            if (rank[adj[i]] < r) {
                m.before_rank[k] = rank[adj[i]];
                m.before[k++] = adj[i];
            }
    }
    m.start[V] = uint32_t(k);
}

namespace {

// The prediction of rank r's residual on one axis: the mean of its earlier neighbours' decoded
// residuals (summed in ascending vertex index, then divided once), or 0 without any.
inline double predict_one(const MeshPredictor& m, const double* axis, uint32_t r) {
    uint32_t b = m.start[r], e = m.start[r + 1];
    if (b == e) return 0.0;
    double s = 0.0;
    for (uint32_t i = b; i < e; ++i)
        s += axis[m.before[i]];
    return s / double(e - b);
}

} // namespace

bool mesh_forward(const MeshPredictor& m, int64_t* q, const double* residual, double step,
                  double* scratch) {
    const uint32_t V = m.vertex_count;
    for (size_t a = 0; a < 3; ++a) {
        const double* in = residual + a * V;
        double* rh = scratch + a * V;
        int64_t* qa = q + a * V;
        for (uint32_t r = 0; r < V; ++r) {
            uint32_t v = m.order[r];
            double p = predict_one(m, rh, r);
            double e = in[v] - p;
            if (!quantize(&qa[r], &e, 1, step)) return false;
            double d;
            dequantize(&d, &qa[r], 1, step);
            rh[v] = p + d;
        }
    }
    return true;
}

void mesh_inverse(const MeshPredictor& m, double* residual, const int64_t* q, double step) {
    const uint32_t V = m.vertex_count;
    for (size_t a = 0; a < 3; ++a) {
        double* rh = residual + a * V;
        const int64_t* qa = q + a * V;
        for (uint32_t r = 0; r < V; ++r) {
            uint32_t v = m.order[r];
            double p = predict_one(m, rh, r);
            double d;
            dequantize(&d, &qa[r], 1, step);
            rh[v] = p + d;
        }
    }
}

} // namespace hdmc
