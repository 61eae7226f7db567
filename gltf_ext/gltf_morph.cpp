// Reading an EXT_hdmc_morph_compression document for playback and evaluation: every morph
// primitive with its frames (decoded when asked) and NORMAL targets, as the viewer and
// `hdmc eval` use it, and the vertex matching between two versions of one primitive.

#include "gltf_codec.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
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

std::vector<uint32_t> match_vertices(const MorphPrimitive& a, const MorphPrimitive& b,
                                     bool* identity) {
    const size_t V = a.vertex_count, W = b.vertex_count, T = a.target_count;
    // Draco may also split vertices (a non-manifold one becomes several points): then the
    // counts differ and every point is matched.
    const bool renumbered = b.draco_base && !a.draco_base;
    if (b.target_count != T || (W != V && !renumbered))
        throw Error(b.where + ": " + std::to_string(b.target_count) + " targets of " +
                    std::to_string(W) + " vertices, the original has " + std::to_string(T) +
                    " of " + std::to_string(V));
    std::vector<uint32_t> map(W);
    std::iota(map.begin(), map.end(), 0u);
    if (identity) *identity = !renumbered;
    if (!renumbered) return map;
    if (a.base.size() != V * 3 || b.base.size() != W * 3 || a.targets.size() != T * V * 3 ||
        b.targets.size() != T * W * 3)
        throw Error(b.where + ": the targets must be decoded to match vertices");
    // Scored on the base above all: Draco codes it far finer (14 bits by default) than a step,
    // so there the true vertex is nearest, while a neighbour can lie nearer in a coded target
    // where the vertices are denser than the step. The base normals (a unit of difference
    // weighs as 1/1000 of the diagonal) tell apart the coincident vertices of a hard edge; the
    // targets, weighted down, those that coincide in the base alone (closed lips).
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < V * 3; ++i) {
        lo[i % 3] = std::min(lo[i % 3], a.base[i]);
        hi[i % 3] = std::max(hi[i % 3], a.base[i]);
    }
    double diag2 = 0;
    for (int c = 0; c < 3; ++c)
        diag2 += double(hi[c] - lo[c]) * (hi[c] - lo[c]);
    const double diag = diag2 > 0 ? std::sqrt(diag2) : 1.0;
    // Cells of about two vertices each over the box (flat boxes too).
    double volume = 1;
    for (int c = 0; c < 3; ++c)
        volume *= std::max(double(hi[c] - lo[c]), diag * 1e-3);
    const double cell =
        std::max(std::cbrt(volume * 2 / double(std::max<size_t>(V, 1))), diag * 1e-6);
    long dims[3];
    for (int c = 0; c < 3; ++c)
        dims[c] = std::min<long>(long((hi[c] - lo[c]) / cell) + 1, 1 << 20);
    auto cell_of = [&](const float* p, int c) {
        return std::clamp<long>(long((p[c] - lo[c]) / cell), 0, dims[c] - 1);
    };
    auto key = [&](long x, long y, long z) { return (x * dims[1] + y) * dims[2] + z; };
    std::map<long, std::vector<uint32_t>> grid;
    for (uint32_t i = 0; i < V; ++i) {
        const float* p = &a.base[i * 3];
        grid[key(cell_of(p, 0), cell_of(p, 1), cell_of(p, 2))].push_back(i);
    }
    const bool normals = a.normals.size() == V * 3 && b.normals.size() == W * 3;
    const double wn = (diag * 1e-3) * (diag * 1e-3), wt = 1e-4 / double(std::max<size_t>(T, 1));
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
    auto target_score = [&](uint32_t j, uint32_t i) {
        double s = 0;
        for (size_t t = 0; t < T; ++t)
            for (size_t c = 0; c < 3; ++c) {
                const double d = double(a.base[j * 3 + c]) + a.targets[(t * V + j) * 3 + c] -
                                 (double(b.base[i * 3 + c]) + b.targets[(t * W + i) * 3 + c]);
                s += d * d;
            }
        return wt * s;
    };
    for (uint32_t i = 0; i < W; ++i) {
        const float* p = &b.base[i * 3];
        const long cx = cell_of(p, 0), cy = cell_of(p, 1), cz = cell_of(p, 2);
        double best = INFINITY;
        uint32_t found = 0;
        // Rings of cells until one holds a candidate and no vertex outside could score lower.
        for (long r = 0; r <= std::max({dims[0], dims[1], dims[2]}); ++r) {
            for (long x = cx - r; x <= cx + r; ++x)
                for (long y = cy - r; y <= cy + r; ++y)
                    for (long z = cz - r; z <= cz + r; ++z) {
                        if (std::max({std::labs(x - cx), std::labs(y - cy), std::labs(z - cz)}) !=
                                r || // inner rings were searched already
                            x < 0 ||
                            y < 0 || z < 0 || x >= dims[0] || y >= dims[1] || z >= dims[2])
                            continue;
                        auto it = grid.find(key(x, y, z));
                        if (it == grid.end()) continue;
                        for (uint32_t j : it->second) {
                            double s = base_score(j, i);
                            if (s >= best) continue; // the targets only add
                            s += target_score(j, i);
                            if (s < best) best = s, found = j;
                        }
                    }
            // Every vertex outside ring r is over r * cell away in the base alone.
            if (best < INFINITY && best <= (double(r) * cell) * (double(r) * cell)) break;
        }
        map[i] = found;
    }
    return map;
}

} // namespace hdmc::gltf
