// Reading an EXT_hdmc_morph_compression document for playback and evaluation: every morph
// primitive with its frames (decoded when asked) and NORMAL targets, as the viewer and
// `hdmc eval` use it, and the vertex matching between two versions of one primitive.

#include "gltf_codec.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <numeric>
#include <set>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "draco_io.h"
#include "gltf_doc.h"

namespace hdmc::gltf {

using namespace detail;

// NORMAL of a primitive for MorphPrimitive: the base, and the target deltas from the extension's
// NORMAL stream (kept as bytes; decoded when decode is true) or from plain accessors. `held`
// counts the bytes returned so far, checked against the budget before each allocation.
static void load_morph_normals(const Doc& d, const Prim& r, bool decode, MorphPrimitive& mp,
                               double& held) {
    auto need = [&](double bytes, const std::string& what) {
        held += bytes;
        if (d.limits.max_memory && held > double(d.limits.max_memory))
            d.fail(r.where + ": " + what + " over the memory budget (" +
                   std::to_string(d.limits.max_memory) + " bytes in all)");
    };
    auto base = r.base_attributes.find("NORMAL");
    if (base == r.base_attributes.end()) return; // NORMAL target deltas would add to nothing
    need(double(base->second.size()) * 4, "NORMAL");
    mp.normals = base->second;
    const tinygltf::Primitive& pr = d.model.meshes[r.mesh].primitives[r.prim];
    std::vector<int> acc(r.T, -1);
    bool any = false;
    for (size_t t = 0; t < r.T; ++t) {
        auto it = pr.targets[t].find("NORMAL");
        if (it != pr.targets[t].end()) acc[t] = it->second, any = true;
    }
    auto stream = r.hdmc_ext.attributes.find("NORMAL");
    if (!any && stream == r.hdmc_ext.attributes.end()) return;
    const size_t n = r.V * 3;
    if (stream != r.hdmc_ext.attributes.end()) {
        std::string w = r.where + ".extensions." + kExtensionName + ".attributes.NORMAL";
        size_t length = 0;
        const uint8_t* bytes = view_bytes(d, stream->second, w, &length);
        need(double(length), "the NORMAL stream");
        mp.normal_stream.assign(bytes, bytes + length);
        if (!decode) return;
        need(double(r.T) * double(n) * 4, "NORMAL targets of " + std::to_string(r.T) + " x " +
                                              std::to_string(r.V) + " vertices");
        decode_stream_deltas(d, r, bytes, length, mp.normals.data(), w, mp.normal_targets);
        for (size_t t = 0; t < r.T; ++t) // coded as the base; a player shows the base
            if (acc[t] < 0) std::fill_n(&mp.normal_targets[t * n], n, 0.0f);
        return;
    }
    need(double(r.T) * double(n) * 4,
         "NORMAL targets of " + std::to_string(r.T) + " x " + std::to_string(r.V) + " vertices");
    mp.normal_targets.assign(r.T * n, 0.0f);
    for (size_t t = 0; t < r.T; ++t) {
        if (acc[t] < 0) continue;
        std::vector<double> delta = read_accessor(
            d, acc[t], r.where + ".targets[" + std::to_string(t) + "].NORMAL", TINYGLTF_TYPE_VEC3);
        // As read_frames forms positions: the frame in double, then its float delta.
        for (size_t k = 0; k < n; ++k)
            mp.normal_targets[t * n + k] = float(double(mp.normals[k]) + delta[k]) - mp.normals[k];
    }
}

MorphDocument load_morph_document(const std::string& path, bool decode_targets,
                                  const Limits& limits) {
    Doc d = load_doc(path, limits);
    MorphDocument out;
    double held = 0; // bytes of the primitives returned, against limits.max_memory
    for (Prim& r : morph_prims(d)) {
        MorphPrimitive mp;
        mp.mesh = int(r.mesh);
        mp.primitive = int(r.prim);
        mp.where = r.where;
        const tinygltf::Mesh& mesh = d.model.meshes[r.mesh];
        mp.mesh_name = mesh.name;
        mp.vertex_count = r.V;
        mp.target_count = r.T;
        mp.base = r.base;
        mp.indices = r.indices;
        mp.draco_base = r.draco;
        mp.weights.assign(r.T, 0.0f);
        for (size_t t = 0; t < r.T && t < mesh.weights.size(); ++t)
            mp.weights[t] = float(mesh.weights[t]);
        if (mesh.extras.IsObject() && mesh.extras.Has("targetNames") &&
            mesh.extras.Get("targetNames").IsArray()) {
            const tinygltf::Value& names = mesh.extras.Get("targetNames");
            for (size_t t = 0; t < names.ArrayLen(); ++t)
                mp.target_names.push_back(names.Get(int(t)).IsString()
                                              ? names.Get(int(t)).Get<std::string>()
                                              : std::string());
        }
        if (r.hdmc) {
            mp.compressed = true;
            mp.stream_base = r.hdmc_ext.base;
            mp.delta = r.hdmc_ext.delta;
            hdmc_stream_info info;
            // Decoded even when the caller decodes again (the viewer, frame by frame): a file
            // whose stream fails anywhere is refused on load, as decode refuses it.
            auto stream = prim_stream(d, r, info, mp.targets);
            mp.stream.assign(stream.first, stream.first + stream.second);
            if (!decode_targets) std::vector<float>().swap(mp.targets);
            // Every attribute stream checked; with decode_targets the NORMAL one is decoded
            // again below, into the primitive.
            decode_target_attributes(d, r, nullptr, nullptr);
        } else {
            std::vector<float> frames = read_frames(d, r);
            mp.targets.resize(r.T * r.V * 3);
            for (size_t i = 0; i < mp.targets.size(); ++i)
                mp.targets[i] = frames[r.V * 3 + i] - r.base[i % (r.V * 3)];
        }
        held += double(mp.base.size() + mp.targets.size() + mp.indices.size()) * 4 +
                double(mp.stream.size());
        if (limits.max_memory && held > double(limits.max_memory))
            d.fail(r.where + ": its positions are over the memory budget (" +
                   std::to_string(limits.max_memory) + " bytes in all)");
        load_morph_normals(d, r, decode_targets, mp, held);
        out.primitives.push_back(std::move(mp));
    }
    const tinygltf::Model& m = d.model;
    for (size_t a = 0; a < m.animations.size(); ++a)
        for (size_t c = 0; c < m.animations[a].channels.size(); ++c) {
            const tinygltf::AnimationChannel& ch = m.animations[a].channels[c];
            if (ch.target_path != "weights") continue;
            std::string w =
                "animations[" + std::to_string(a) + "].channels[" + std::to_string(c) + "]";
            if (ch.sampler < 0 || size_t(ch.sampler) >= m.animations[a].samplers.size())
                d.fail(w + ": sampler " + std::to_string(ch.sampler) + " out of range");
            if (ch.target_node < 0 || size_t(ch.target_node) >= m.nodes.size())
                d.fail(w + ": node " + std::to_string(ch.target_node) + " out of range");
            const tinygltf::AnimationSampler& s = m.animations[a].samplers[size_t(ch.sampler)];
            WeightsTrack tr;
            tr.animation = int(a);
            tr.channel = int(c);
            tr.node = ch.target_node;
            tr.mesh = m.nodes[size_t(ch.target_node)].mesh;
            tr.animation_name = m.animations[a].name;
            tr.interpolation = s.interpolation.empty() ? "LINEAR" : s.interpolation;
            tr.times =
                to_float(read_accessor(d, s.input, w + ".sampler.input", TINYGLTF_TYPE_SCALAR));
            tr.values =
                to_float(read_accessor(d, s.output, w + ".sampler.output", TINYGLTF_TYPE_SCALAR));
            out.tracks.push_back(std::move(tr));
        }
    return out;
}

namespace {

// A vertex as match_vertices scores it: base, base normal, then the position in every target
// (base + delta), in double as the score forms them. The score is the weighted squared distance
// of two such points, so a k-d tree over them bounds it from below.
struct MatchPoints {
    const MorphPrimitive& p;
    size_t count, targets;
    bool normals;
    size_t dims() const { return 3 + (normals ? 3 : 0) + 3 * targets; }
    double at(uint32_t j, size_t d) const {
        if (d < 3) return p.base[j * 3 + d];
        if (normals) {
            if (d < 6) return p.normals[j * 3 + d - 3];
            d -= 3;
        }
        const size_t t = d / 3 - 1, c = d % 3;
        return double(p.base[j * 3 + c]) + p.targets[(t * count + j) * 3 + c];
    }
    bool finite() const {
        for (uint32_t j = 0; j < count; ++j)
            for (size_t d = 0; d < dims(); ++d)
                if (!std::isfinite(at(j, d))) return false;
        return true;
    }
    // Indices in lexicographic order of their points, each run of equal points once, by its
    // lowest index: equal points score alike against anything, so one stands for all (and a
    // file of many copies of one point costs one search, not one per copy).
    std::vector<uint32_t> distinct(std::vector<uint32_t>* group_of = nullptr) const {
        std::vector<uint32_t> order(count);
        std::iota(order.begin(), order.end(), 0u);
        const size_t D = dims();
        auto compare = [&](uint32_t x, uint32_t y) {
            for (size_t d = 0; d < D; ++d) {
                const double u = at(x, d), v = at(y, d);
                if (u != v) return u < v ? -1 : 1;
            }
            return 0;
        };
        std::sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) {
            const int c = compare(x, y);
            return c ? c < 0 : x < y;
        });
        std::vector<uint32_t> out;
        if (group_of) group_of->assign(count, 0);
        for (size_t k = 0; k < order.size(); ++k) {
            if (k == 0 || compare(order[k - 1], order[k]) != 0) out.push_back(order[k]);
            if (group_of) (*group_of)[order[k]] = uint32_t(out.size() - 1);
        }
        return out;
    }
};

struct OverBudget {};

// Median splits on the dimension of greatest weighted spread; a search descends the near side
// first and enters a far side only while the weighted distance to its half-space (summed over
// the split dimensions on the way, as Arya and Mount's incremental distance) can still beat the
// best score. Every node and candidate counts as a step against a budget fixed up front, so a
// geometry that defeats the pruning (points spread evenly about the query) ends in an Error
// instead of a quadratic search.

class MatchTree {
  public:
    struct Query {
        std::vector<double> q, off;  // the query's point; per dimension, the cell's distance
        double best = 0;             // score to beat (the tolerance until a candidate is found)
        uint32_t found = UINT32_MAX; // UINT32_MAX while none is within the tolerance
        size_t steps = 0, budget = 0;
    };

    MatchTree(const MatchPoints& pts, std::vector<double> weights, std::vector<uint32_t> points)
        : pts_(pts), w_(std::move(weights)), perm_(std::move(points)), lo_(w_.size(), INFINITY),
          hi_(w_.size(), -INFINITY) {
        for (uint32_t j : perm_)
            for (size_t d = 0; d < w_.size(); ++d)
                lo_[d] = std::min(lo_[d], pts_.at(j, d)), hi_[d] = std::max(hi_[d], pts_.at(j, d));
        nodes_.reserve(perm_.size() / (kLeaf / 2) + 1);
        build(0, uint32_t(perm_.size()));
    }

    // score(js, n, query) scores the n originals js[] of a leaf (at most kLeaf) against the
    // query, counting its steps. The search starts
    // from the distance to the bounding box, as the splits never see a dimension in which the
    // points do not vary (a line, a slab): a point off it is pruned at the root.
    template <class Score> void search(Query& s, const Score& score) const {
        double bound = 0;
        for (size_t d = 0; d < w_.size(); ++d) {
            s.off[d] = std::max({lo_[d] - s.q[d], s.q[d] - hi_[d], 0.0});
            bound += w_[d] * s.off[d] * s.off[d];
        }
        visit(0, bound, s, score);
    }

    static constexpr uint32_t kLeaf = 8;

  private:
    static constexpr unsigned kDeep = 64;
    struct Node {
        uint32_t begin, end;
        int32_t left = -1, right = -1;
        uint32_t dim = 0;
        double split = 0;
        bool ties_left = false;
    };
    const MatchPoints& pts_;
    std::vector<double> w_;
    std::vector<uint32_t> perm_;
    std::vector<double> lo_, hi_; // bounding box
    std::vector<Node> nodes_;

    int32_t build(uint32_t begin, uint32_t end, unsigned depth = 0) {
        const int32_t id = int32_t(nodes_.size());
        nodes_.push_back({begin, end});
        if (end - begin <= kLeaf) return id;
        size_t dim = 0;
        double widest = 0;
        for (size_t d = 0; d < w_.size(); ++d) {
            // The whole box's spread bounds the node's: a target dimension rarely needs the
            // pass over the node's points (the same choice, a fraction of the cost).
            if (w_[d] * (hi_[d] - lo_[d]) * (hi_[d] - lo_[d]) <= widest) continue;
            double lo = INFINITY, hi = -INFINITY;
            for (uint32_t k = begin; k < end; ++k) {
                const double v = pts_.at(perm_[k], d);
                lo = std::min(lo, v), hi = std::max(hi, v);
            }
            const double spread = w_[d] * (hi - lo) * (hi - lo);
            if (spread > widest) widest = spread, dim = d;
        }
        if (widest <= 0) return id; // cannot happen for distinct points; a leaf all the same
        const uint32_t mid = begin + (end - begin) / 2;
        std::nth_element(perm_.begin() + begin, perm_.begin() + mid, perm_.begin() + end,
                         [&](uint32_t x, uint32_t y) { return pts_.at(x, dim) < pts_.at(y, dim); });
        const double split = pts_.at(perm_[mid], dim);
        // Points equal to the split all on one side (the smaller, or the only one possible), so
        // that a query equal to it goes where they are: split at the median index, they could
        // lie on both, and a query that is a copy of one would first search the wrong side,
        // with nothing near to prune by (thousands of steps each where the base has few
        // distinct points). Unbalanced splits peel equal points off; past kDeep levels of them
        // the median index keeps the depth logarithmic.
        auto at = [&](uint32_t j) { return pts_.at(j, dim); };
        auto first = perm_.begin() + begin, last = perm_.begin() + end;
        const auto below = std::partition(first, last, [&](uint32_t j) { return at(j) < split; });
        const auto equal = std::partition(below, last, [&](uint32_t j) { return at(j) == split; });
        const uint32_t L = uint32_t(below - first), R = uint32_t(last - equal);
        bool ties_left = R == 0 ? false : L == 0 ? true : L <= R;
        uint32_t cut = begin + (ties_left ? uint32_t(equal - first) : L);
        if (depth >= kDeep) {
            std::nth_element(first, perm_.begin() + mid, last,
                             [&](uint32_t x, uint32_t y) { return at(x) < at(y); });
            ties_left = false, cut = mid;
        }
        const int32_t left = build(begin, cut, depth + 1), right = build(cut, end, depth + 1);
        Node& n = nodes_[size_t(id)];
        n.left = left, n.right = right, n.dim = uint32_t(dim), n.split = split;
        n.ties_left = ties_left;
        return id;
    }

    template <class Score>
    void visit(int32_t id, double bound, Query& s, const Score& score) const {
        // The bound sums rounded terms in another order than the score: a little slack keeps
        // a subtree whose best point ties the best score, so ties go to the lowest index.
        if (bound > s.best * (1 + 1e-9)) return;
        const Node& n = nodes_[size_t(id)];
        if (n.left < 0) {
            score(&perm_[n.begin], n.end - n.begin, s);
            return;
        }
        if (++s.steps > s.budget) throw OverBudget();
        // Left holds values below the split (and equal ones when ties_left), right the others
        // (after kDeep levels, equal ones on both sides): either way the far side lies at least
        // |diff| away in this dimension.
        const double diff = s.q[n.dim] - n.split, old = s.off[n.dim];
        const bool left = n.ties_left ? diff <= 0 : diff < 0;
        visit(left ? n.left : n.right, bound, s, score);
        s.off[n.dim] = diff;
        visit(left ? n.right : n.left, bound + w_[n.dim] * (diff * diff - old * old), s, score);
        s.off[n.dim] = old;
    }
};

} // namespace

std::vector<uint32_t> match_vertices(const MorphPrimitive& a, const MorphPrimitive& b,
                                     bool* identity, MatchStats* stats) {
    const size_t V = a.vertex_count, W = b.vertex_count, T = a.target_count;
    // Draco may also split vertices (a non-manifold one becomes several points): then the
    // counts differ and every point is matched. A compressed primitive whose base is the
    // file's (not its stream's) may be in vertex cache and fetch order: matched too.
    const bool renumbered = (b.draco_base && !a.draco_base) ||
                            (b.compressed && !b.stream_base && !b.draco_base && !a.compressed);
    if (b.target_count != T || (W != V && !renumbered))
        throw Error(b.where + ": " + std::to_string(b.target_count) + " targets of " +
                    std::to_string(W) + " vertices, the original has " + std::to_string(T) +
                    " of " + std::to_string(V));
    std::vector<uint32_t> map(W);
    std::iota(map.begin(), map.end(), 0u);
    if (identity) *identity = !renumbered;
    if (!renumbered) return map;
    // A file base that is the original's exactly (--raw-base) is in the original's order.
    if (!b.draco_base && W == V && a.base.size() == V * 3 && a.base == b.base) {
        if (identity) *identity = true;
        return map;
    }
    if (a.base.size() != V * 3 || b.base.size() != W * 3 || a.targets.size() != T * V * 3 ||
        b.targets.size() != T * W * 3)
        throw Error(b.where + ": the targets must be decoded to match vertices");
    if (W == 0) return map;
    if (V == 0) throw Error(b.where + ": no original vertex to match its points to");
    if (V > UINT32_MAX - 1 || W > UINT32_MAX - 1)
        throw Error(b.where + ": too many vertices to match");
    // Scored on the base above all: Draco codes it far finer (14 bits by default) than a step,
    // so there the true vertex is nearest, while a neighbour can lie nearer in a coded target
    // where the vertices are denser than the step. The base normals (a unit of difference
    // weighs as 1/1000 of the diagonal) tell apart the coincident vertices of a hard edge; the
    // targets, weighted down, those that coincide in the base alone (closed lips); equal scores
    // go to the lowest index.
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < V * 3; ++i) {
        lo[i % 3] = std::min(lo[i % 3], double(a.base[i]));
        hi[i % 3] = std::max(hi[i % 3], double(a.base[i]));
    }
    double diag2 = 0;
    for (int c = 0; c < 3; ++c)
        diag2 += (hi[c] - lo[c]) * (hi[c] - lo[c]);
    const double diag = diag2 > 0 ? std::sqrt(diag2) : 1.0;
    // A point farther than this from every original vertex shows none of them: Draco's
    // quantisation moves a vertex by 2^-bits of the extent, so 1/16 of the diagonal admits any
    // base of 5 bits or more, and refusing the rest ends the search of a foreign base early.
    const double tolerance = diag / 16;
    const bool normals = a.normals.size() == V * 3 && b.normals.size() == W * 3;
    const double wn = (diag * 1e-3) * (diag * 1e-3), wt = 1e-4 / double(std::max<size_t>(T, 1));
    const MatchPoints pa{a, V, T, normals}, pb{b, W, T, normals};
    if (!pa.finite() || !pb.finite())
        throw Error(b.where + ": a position or normal to match is not finite");
    auto base_score = [&](uint32_t j, uint32_t i) {
        double s = 0;
        for (size_t c = 0; c < 3; ++c) {
            const double d = double(a.base[j * 3 + c]) - b.base[i * 3 + c];
            s += d * d;
            if (!normals) continue;
            const double dn = double(a.normals[j * 3 + c]) - b.normals[i * 3 + c];
            s += wn * dn * dn;
        }
        return s;
    };
    // base + the targets' score, or as soon as it exceeds `best` some value over it (the sum
    // of squares only grows, rounded too, so the comparison with best is what the whole sum
    // would give); `summed` counts the targets it took.
    auto target_score = [&](uint32_t j, uint32_t i, double base, double best, size_t& summed) {
        double s = 0;
        for (size_t t = 0; t < T; ++t) {
            for (size_t c = 0; c < 3; ++c) {
                const double d = double(a.base[j * 3 + c]) + a.targets[(t * V + j) * 3 + c] -
                                 (double(b.base[i * 3 + c]) + b.targets[(t * W + i) * 3 + c]);
                s += d * d;
            }
            if (base + wt * s > best) return summed += t + 1, base + wt * s;
        }
        summed += T;
        return base + wt * s;
    };
    std::vector<double> weights(pa.dims(), wt);
    for (size_t d = 0; d < 3; ++d)
        weights[d] = 1;
    for (size_t d = 3; d < (normals ? 6 : 3); ++d)
        weights[d] = wn;
    std::vector<uint32_t> group;
    const std::vector<uint32_t> originals = pa.distinct(), queries = pb.distinct(&group);
    const size_t distinct_originals = originals.size();
    MatchTree tree(pa, weights, originals);
    // What a tree search costs on a mesh, with room to spare (a mesh takes a tenth of it or
    // less): a few nodes and candidates per level, a few trajectory scores (up to T steps
    // each) per point; counted over the originals too, so that a few points may search a large
    // tree through. At the budget a search has taken a second or two.
    size_t levels = 1;
    while ((size_t(1) << levels) < distinct_originals)
        ++levels;
    MatchTree::Query s;
    s.budget = (queries.size() + distinct_originals) * (16 * (levels + 2) + 4 * (T + 1));
    s.off.assign(pa.dims(), 0.0);
    s.q.resize(pa.dims());
    uint32_t i = 0;
    // A leaf's candidates in the order of their base scores: the nearest in the base is most
    // likely the answer, and once it holds the best score the others' bases alone exceed it,
    // instead of each summing T targets whose weight is small.
    auto score = [&](const uint32_t* js, size_t n, MatchTree::Query& st) {
        std::pair<double, uint32_t> leaf[MatchTree::kLeaf];
        assert(n <= MatchTree::kLeaf);
        size_t m = 0;
        for (size_t k = 0; k < n; ++k) {
            if (++st.steps > st.budget) throw OverBudget();
            const double v = base_score(js[k], i);
            if (v <= st.best) leaf[m++] = {v, js[k]}; // the targets only add
        }
        // Insertion sort: at most kLeaf entries (std::sort's unrolled prologue reads as past the
        // array to GCC's bounds warning).
        for (size_t k = 1; k < m; ++k)
            for (size_t l = k; l > 0 && leaf[l] < leaf[l - 1]; --l)
                std::swap(leaf[l], leaf[l - 1]);
        for (size_t k = 0; k < m && leaf[k].first <= st.best; ++k) {
            const uint32_t j = leaf[k].second;
            if (st.steps > st.budget) throw OverBudget();
            const double v = target_score(j, i, leaf[k].first, st.best, st.steps);
            if (v < st.best || (v == st.best && j < st.found)) st.best = v, st.found = j;
        }
    };
    std::vector<uint32_t> answer(queries.size());
    for (size_t k = 0; k < queries.size(); ++k) {
        i = queries[k];
        for (size_t d = 0; d < s.q.size(); ++d)
            s.q[d] = pb.at(i, d);
        s.best = tolerance * tolerance;
        s.found = UINT32_MAX;
        try {
            tree.search(s, score);
        } catch (const OverBudget&) {
            if (stats) stats->steps = s.steps, stats->budget = s.budget;
            throw Error(b.where + ": its points cannot be told apart within " +
                        std::to_string(s.budget) + " search steps (" +
                        std::to_string(distinct_originals) +
                        " original vertices lie too evenly about them)");
        }
        if (s.found == UINT32_MAX) {
            char line[200];
            std::snprintf(line, sizeof line,
                          ": point %u (%g, %g, %g) of the Draco base lies farther than %g "
                          "(1/16 of the original's diagonal) from every original vertex",
                          unsigned(i), double(b.base[i * 3]), double(b.base[i * 3 + 1]),
                          double(b.base[i * 3 + 2]), tolerance);
            if (stats) stats->steps = s.steps, stats->budget = s.budget;
            throw Error(b.where + line);
        }
        answer[k] = s.found;
    }
    for (size_t m = 0; m < W; ++m)
        map[m] = answer[group[m]];
    if (stats) stats->steps = s.steps, stats->budget = s.budget;
    return map;
}

} // namespace hdmc::gltf
