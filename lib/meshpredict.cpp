#include "meshpredict.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <memory>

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
    m.before_rank.resize(total);
    size_t k = 0;
    for (uint32_t r = 0; r < V; ++r) {
        m.start[r] = uint32_t(k);
        uint32_t v = m.order[r];
        for (size_t i = first[v]; i < end[v]; ++i)
            if (rank[adj[i]] < r) m.before_rank[k++] = rank[adj[i]];
    }
    m.start[V] = uint32_t(k);
    m.before_padded.assign(size_t(V) * MeshPredictor::kPadded, V);
    for (uint32_t r = 0; r < V; ++r)
        for (uint32_t i = m.start[r], j = 0; i < m.start[r + 1] && j < MeshPredictor::kPadded;
             ++i, ++j)
            m.before_padded[size_t(r) * MeshPredictor::kPadded + j] = m.before_rank[i];

    // Parallelograms: for each triangle (v, a, b), with a and b visited before v, the first
    // (smallest index) vertex c != v opposite the edge {a, b} in another triangle, visited
    // before v.
    std::vector<std::pair<uint64_t, uint32_t>> opposite; // sorted edge {lo, hi} -> third vertex
    opposite.reserve(triangle_count * 3);
    for (size_t t = 0; t < triangle_count; ++t) {
        const uint32_t* x = indices + t * 3;
        if (x[0] == x[1] || x[1] == x[2] || x[2] == x[0]) continue;
        for (int e = 0; e < 3; ++e) {
            uint32_t a = x[e], b = x[(e + 1) % 3], c = x[(e + 2) % 3];
            opposite.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), c});
        }
    }
    std::sort(opposite.begin(), opposite.end());
    // The parallelogram of entry i of an edge's run: the smallest c in the run ranked before v
    // (rank[c] < rank[v] already excludes c == v). A scan of the run per entry is quadratic in
    // its length, and a hostile mesh (one triangle repeated, a "book" of triangles on one edge)
    // puts every triangle on one edge; instead each run is walked once in rank order with a
    // running minimum: O(k log k) for a run of k, O(1) for the manifold runs of 2.
    constexpr uint32_t kNone = UINT32_MAX;
    std::vector<uint32_t> across(opposite.size(), kNone); // entry -> c, or kNone
    std::vector<std::pair<uint32_t, uint32_t>> by_rank;   // (rank[c], position in the run)
    for (size_t g = 0; g < opposite.size();) {
        size_t h = g + 1;
        while (h < opposite.size() && opposite[h].first == opposite[g].first)
            ++h;
        if (h - g == 2) {
            uint32_t c0 = opposite[g].second, c1 = opposite[g + 1].second;
            if (rank[c1] < rank[c0]) across[g] = c1;
            if (rank[c0] < rank[c1]) across[g + 1] = c0;
        } else if (h - g > 2) {
            by_rank.clear();
            by_rank.reserve(h - g);
            for (size_t i = g; i < h; ++i)
                by_rank.push_back({rank[opposite[i].second], uint32_t(i - g)});
            std::sort(by_rank.begin(), by_rank.end());
            uint32_t smallest = kNone; // c over the entries of strictly lower rank
            for (size_t i = 0; i < by_rank.size();) {
                size_t j = i;
                for (; j < by_rank.size() && by_rank[j].first == by_rank[i].first; ++j)
                    across[g + by_rank[j].second] = smallest;
                // Entries of one rank are copies of one vertex.
                smallest = std::min(smallest, opposite[g + by_rank[i].second].second);
                i = j;
            }
        }
        g = h;
    }
    // Per rank in the order of opposite (the summation order), as CSR: count, then fill.
    auto parallelogram_rank = [&](size_t i) {
        uint32_t a = uint32_t(opposite[i].first >> 32), b = uint32_t(opposite[i].first);
        uint32_t r = rank[opposite[i].second];
        return across[i] != kNone && rank[a] < r && rank[b] < r ? r : kNone;
    };
    m.para_start.assign(size_t(V) + 1, 0);
    for (size_t i = 0; i < opposite.size(); ++i) {
        uint32_t r = parallelogram_rank(i);
        if (r != kNone) ++m.para_start[r + 1];
    }
    for (uint32_t r = 0; r < V; ++r)
        m.para_start[r + 1] += m.para_start[r];
    m.para.assign(size_t(m.para_start[V]) * 3, 0);
    std::vector<uint32_t> next(m.para_start.begin(), m.para_start.end() - 1);
    for (size_t i = 0; i < opposite.size(); ++i) {
        uint32_t r = parallelogram_rank(i);
        if (r == kNone) continue;
        uint32_t* t = &m.para[size_t(next[r]++) * 3];
        t[0] = rank[uint32_t(opposite[i].first >> 32)];
        t[1] = rank[uint32_t(opposite[i].first)];
        t[2] = rank[across[i]];
    }
}

namespace {

// The closed-loop prediction of one axis, shared by encoder and decoder (every operation a
// single IEEE-754 binary64 operation in a fixed order, so both compute the same bits).
//
// Two predictors of rank r's residual: the mean of its earlier neighbours' decoded residuals,
// which averages quantization noise away and is exact for a locally constant residual
// (translation), and the mean of its parallelograms a + b - c, exact for a locally linear one
// (rotation, bending: large motion), but noisier. With parallelograms, they are blended with
// weights from how well each predicted the earlier neighbours (squared sums of absolute
// errors; the parallelograms' square plus step^2, for their larger quantization noise), so that
// each region of the mesh picks its own. Measured in docs/RESULTS.md.
//
// The three axes are independent; they are processed side by side, rank by rank, so that their
// dependency chains (each prediction waits for the neighbours just decoded) overlap.
class Predictor {
  public:
    Predictor(const MeshPredictor& m, double step)
        // Not zeroed (a memset of 9 V doubles per frame, 2-3 % of best-mode decoding): a rank is
        // only read once it is decoded, as an earlier neighbour.
        : m_(m), blend_(m.blend), noise_(step * step),
          decoded_(new double[size_t(m.vertex_count) * 3]),
          mean_error_(new double[m.blend ? size_t(m.vertex_count) * 3 : 0]),
          para_error_(new double[m.blend ? size_t(m.vertex_count) * 3 : 0]) {}

    // The predictions of rank r on the three axes.
    void predict(uint32_t r, double* p) {
        const double* d = decoded_.get();
        const uint32_t* nb = m_.before_rank.data();
        uint32_t b = m_.start[r], e = m_.start[r + 1];
        has_para_ = false;
        double s[3] = {0.0, 0.0, 0.0};
        if (!blend_) {
            for (uint32_t i = b; i < e; ++i)
                for (int a = 0; a < 3; ++a)
                    s[a] += d[size_t(nb[i]) * 3 + a];
            for (int a = 0; a < 3; ++a)
                p[a] = mean_[a] = b == e ? 0.0 : s[a] / double(e - b);
            return;
        }
        // One pass over the neighbours for the mean and both error sums.
        double em[3] = {0.0, 0.0, 0.0}, ep[3] = {0.0, 0.0, 0.0};
        for (uint32_t i = b; i < e; ++i)
            for (int a = 0; a < 3; ++a) {
                size_t k = size_t(nb[i]) * 3 + a;
                s[a] += d[k];
                em[a] += mean_error_[k];
                ep[a] += para_error_[k];
            }
        for (int a = 0; a < 3; ++a)
            p[a] = mean_[a] = b == e ? 0.0 : s[a] / double(e - b);
        uint32_t pb = m_.para_start[r], pe = m_.para_start[r + 1];
        if (pb == pe) return;
        has_para_ = true;
        double sp[3] = {0.0, 0.0, 0.0};
        for (uint32_t i = pb; i < pe; ++i) {
            const uint32_t* t = &m_.para[3 * size_t(i)];
            for (int a = 0; a < 3; ++a)
                sp[a] +=
                    d[size_t(t[0]) * 3 + a] + d[size_t(t[1]) * 3 + a] - d[size_t(t[2]) * 3 + a];
        }
        for (int a = 0; a < 3; ++a) {
            para_[a] = sp[a] / double(pe - pb);
            double wm = em[a] * em[a];
            double wp = ep[a] * ep[a] + noise_;
            // wm + wp is 0 only when step^2 underflows.
            if (wm + wp != 0.0) p[a] = (mean_[a] * wp + para_[a] * wm) / (wm + wp);
        }
    }

    // Rank r decoded to value on axis a.
    void update(uint32_t r, int a, double value) {
        size_t k = size_t(r) * 3 + a;
        decoded_[k] = value;
        if (!blend_) return;
        mean_error_[k] = std::fabs(value - mean_[a]);
        para_error_[k] = has_para_ ? std::fabs(value - para_[a]) : mean_error_[k];
    }

    // The decoded residual, axis-major and vertex-indexed.
    void scatter(double* out) const {
        const uint32_t V = m_.vertex_count;
        for (uint32_t r = 0; r < V; ++r)
            for (int a = 0; a < 3; ++a)
                out[size_t(a) * V + m_.order[r]] = decoded_[size_t(r) * 3 + a];
    }

  private:
    const MeshPredictor& m_;
    bool blend_;
    double noise_;
    std::unique_ptr<double[]> decoded_;                 // rank-major, 3 axes
    std::unique_ptr<double[]> mean_error_, para_error_; // rank-major, 3 axes
    double mean_[3] = {0.0, 0.0, 0.0}, para_[3] = {0.0, 0.0, 0.0};
    bool has_para_ = false;
};

} // namespace

bool mesh_forward(const MeshPredictor& m, int64_t* q, const double* residual, double step,
                  double deadzone, double* scratch) {
    const uint32_t V = m.vertex_count;
    Predictor predictor(m, step);
    double p[3];
    for (uint32_t r = 0; r < V; ++r) {
        predictor.predict(r, p);
        for (int a = 0; a < 3; ++a) {
            int64_t* qa = q + size_t(a) * V;
            if (!quantize_deadzone(&qa[r], residual[size_t(a) * V + m.order[r]] - p[a], step,
                                   deadzone))
                return false;
            predictor.update(r, a, p[a] + dequantize_one(qa[r], step));
        }
    }
    predictor.scatter(scratch);
    return true;
}

void mesh_inverse(const MeshPredictor& m, double* residual, const int64_t* q, double step) {
    const uint32_t V = m.vertex_count;
    Predictor predictor(m, step);
    double p[3];
    for (uint32_t r = 0; r < V; ++r) {
        predictor.predict(r, p);
        for (int a = 0; a < 3; ++a)
            predictor.update(r, a, p[a] + dequantize_one(q[size_t(a) * V + r], step));
    }
    predictor.scatter(residual);
}

} // namespace hdmc
