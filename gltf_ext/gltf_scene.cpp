// What is not in HDMC streams: the vertex attributes and indices of every primitive without
// targets, the base of an HDMC primitive that keeps the file's, the other attributes of one
// whose stream supplies its base, skins' inverse bind matrices and animation samplers, coded
// with EXT_meshopt_compression, quantized where glTF (with KHR_mesh_quantization) lets an
// accessor hold integers. A character's bytes are mostly these: its morph targets are a small
// part.
//
// Each accessor is coded by what refers to it; one referred to as two kinds of data, or by
// something this layer leaves alone (morph targets, a Draco or HDMC primitive), keeps its bytes.
// An input's meshopt views were already kept byte for byte (gltf_meshopt.cpp).

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <tuple>

#include <meshoptimizer.h>

#include "gltf_doc.h"

namespace hdmc::gltf::detail {

namespace {

enum class Kind {
    none,     // nothing refers to it (yet)
    keep,     // left as it is
    position, // vertex attributes
    normal,
    tangent,
    texcoord,
    color,
    joints,
    weights,
    attribute, // any other: coded as it is
    indices,
    matrices, // inverse bind matrices
    times,    // animation sampler inputs
    rotation, // animation sampler outputs, by the path they drive
    vector,   // translation, scale
    morph_weights,
    lossless, // anything else coded as it is
};

void claim(std::vector<Kind>& kinds, int accessor, Kind k) {
    if (accessor < 0 || size_t(accessor) >= kinds.size()) return;
    Kind& c = kinds[size_t(accessor)];
    c = c == Kind::none || c == k ? k : Kind::keep;
}

Kind attribute_kind(const std::string& name) {
    auto is = [&](const char* prefix) { return name.rfind(prefix, 0) == 0; };
    if (name == "POSITION") return Kind::position;
    if (name == "NORMAL") return Kind::normal;
    if (name == "TANGENT") return Kind::tangent;
    if (is("TEXCOORD_")) return Kind::texcoord;
    if (is("COLOR_")) return Kind::color;
    if (is("JOINTS_")) return Kind::joints;
    if (is("WEIGHTS_")) return Kind::weights;
    return Kind::attribute;
}

// A primitive is coded here when nothing else codes it: no HDMC stream, no Draco, no targets
// (whose deltas would have to follow any requantization of the base).
bool scene_primitive(const tinygltf::Primitive& pr) {
    return pr.targets.empty() && !pr.extensions.count(kExtensionName) &&
           !pr.extensions.count(kDracoExtension);
}

// What each accessor is coded as; `everything` false: only the attributes besides POSITION
// of primitives whose stream supplies the base (their positions and indices are the stream's).
std::vector<Kind> classify(const tinygltf::Model& m, bool everything) {
    std::vector<Kind> kinds(m.accessors.size(), Kind::none);
    for (const auto& mesh : m.meshes)
        for (const auto& pr : mesh.primitives) {
            bool ours = everything && scene_primitive(pr);
            // An HDMC primitive: its stream supplies POSITION and the indices (base), or takes
            // the file's, which are then coded here like any other (unless Draco codes them).
            auto ext = pr.extensions.find(kExtensionName);
            bool hdmc = ext != pr.extensions.end() && !pr.extensions.count(kDracoExtension);
            bool stream_base = hdmc && parse_hdmc_ext(ext->second).base;
            bool base = ours || (hdmc && !stream_base);
            claim(kinds, pr.indices, base ? Kind::indices : Kind::keep);
            for (const auto& kv : pr.attributes)
                claim(kinds, kv.second,
                      base || (hdmc && kv.first != "POSITION") ? attribute_kind(kv.first)
                                                               : Kind::keep);
            for (const auto& t : pr.targets)
                for (const auto& kv : t)
                    claim(kinds, kv.second, Kind::keep);
        }
    // Skins and animations: coded with everything, else kept (claimed, so that an accessor
    // they share with an attribute keeps its bytes too).
    for (const auto& s : m.skins)
        claim(kinds, s.inverseBindMatrices, everything ? Kind::matrices : Kind::keep);
    for (const auto& an : m.animations) {
        std::vector<Kind> output(an.samplers.size(), Kind::none);
        for (const auto& c : an.channels) {
            if (c.sampler < 0 || size_t(c.sampler) >= an.samplers.size()) continue;
            bool cubic = an.samplers[size_t(c.sampler)].interpolation == "CUBICSPLINE";
            // A cubic spline's tangents are not unit quaternions: no quaternion filter.
            Kind k = c.target_path == "rotation" ? (cubic ? Kind::vector : Kind::rotation)
                     : c.target_path == "translation" || c.target_path == "scale" ? Kind::vector
                     : c.target_path == "weights" ? Kind::morph_weights
                                                  : Kind::keep;
            Kind& o = output[size_t(c.sampler)];
            o = o == Kind::none || o == k ? k : Kind::keep;
        }
        for (size_t s = 0; s < an.samplers.size(); ++s) {
            Kind out = output[s] == Kind::none ? Kind::lossless : output[s];
            claim(kinds, an.samplers[s].input, everything ? Kind::times : Kind::keep);
            claim(kinds, an.samplers[s].output, everything ? out : Kind::keep);
        }
    }
    // Instancing attributes (and anything else) keep their bytes.
    for (const auto& n : m.nodes) {
        auto it = n.extensions.find("EXT_mesh_gpu_instancing");
        if (it == n.extensions.end() || !it->second.IsObject()) continue;
        const tinygltf::Value& at = it->second.Get("attributes");
        if (!at.IsObject()) continue;
        for (const std::string& key : at.Keys())
            if (at.Get(key).IsNumber())
                claim(kinds, int(at.Get(key).GetNumberAsDouble()), Kind::keep);
    }
    return kinds;
}

// The largest extent of the values, over each component.
double extent_of(const std::vector<double>& v, int n) {
    double extent = 0;
    for (int c = 0; c < n; ++c) {
        double lo = INFINITY, hi = -INFINITY;
        for (size_t i = size_t(c); i < v.size(); i += size_t(n))
            lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
        extent = std::max(extent, hi - lo);
    }
    return extent;
}

// Bits of an exponential-filter mantissa that err no more than a grid of step `grid`: a value
// v is stored in steps of 2^(e - mantissa + 1), 2^e > |v|, so the largest magnitude sets it.
int exp_bits_for_grid(const std::vector<double>& v, double grid) {
    double largest = 0;
    for (double x : v)
        largest = std::max(largest, std::fabs(x));
    if (largest == 0 || !(grid > 0)) return largest == 0 ? 1 : 24;
    int e = 0;
    std::frexp(largest, &e);
    int mantissa = int(std::ceil(double(e) + 1 - std::log2(grid)));
    return std::min(24, std::max(1, mantissa));
}

// The grid of `bits` over the values' largest extent (their largest magnitude for one value).
double grid_of(const std::vector<double>& v, int n, int bits) {
    double extent = extent_of(v, n);
    if (extent <= 0)
        for (double x : v)
            extent = std::max(extent, std::fabs(x));
    return extent / std::ldexp(1.0, bits);
}

// Values of [0, 1] as 16-bit normalized integers on a grid of `bits` over their extent (at
// most 16): the low bits are zero, which the vertex codec stores for next to nothing.
std::vector<uint8_t> unit_grid(const std::vector<double>& v, int n, int bits, size_t stride,
                               size_t count) {
    double extent = extent_of(v, n);
    int k = bits + (extent > 0 ? std::max(0, int(std::ceil(-std::log2(extent)))) : 0);
    uint32_t unit = 1u << (16 - std::min(16, k));
    std::vector<uint8_t> out(count * stride, 0);
    for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < n; ++c) {
            double q = std::round(v[i * size_t(n) + size_t(c)] * 65535.0 / unit) * unit;
            uint16_t x = uint16_t(std::min(65535.0, std::max(0.0, q)));
            std::memcpy(&out[i * stride + size_t(c) * 2], &x, 2);
        }
    return out;
}

bool in_unit_range(const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return x >= 0 && x <= 1; });
}

// Unit vectors (xyz of a tangent's xyzw, whose w is +-1) as 8-bit normalized integers on a grid
// of `bits` (at most 8), 4 bytes each.
std::vector<uint8_t> unit_vectors(const std::vector<double>& v, int n, size_t count, int bits) {
    const double scale = double((1 << (std::min(bits, 8) - 1)) - 1), unit = 127.0 / scale;
    std::vector<uint8_t> out(count * 4, 0);
    for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < n; ++c) {
            double x = std::round(v[i * size_t(n) + size_t(c)] * scale) * unit;
            out[i * 4 + size_t(c)] =
                uint8_t(int8_t(std::max(-127.0, std::min(127.0, std::round(x)))));
        }
    return out;
}

// Weights to 8-bit normalized integers that sum to 255 exactly, by largest remainder: each
// gets the floor of its share, the largest fractions one more (ties to the larger weight, then
// the lower index), so no weight moves by a step or more and the largest stays largest.
std::vector<uint8_t> unit_weights(const std::vector<double>& v, size_t count) {
    std::vector<uint8_t> out(count * 4, 0);
    for (size_t i = 0; i < count; ++i) {
        const double* w = &v[i * 4];
        double sum = 0;
        for (int c = 0; c < 4; ++c)
            sum += std::max(0.0, w[c]);
        if (!(sum > 0)) continue;
        double share[4];
        int q[4], total = 0, rank[4] = {0, 1, 2, 3};
        for (int c = 0; c < 4; ++c) {
            share[c] = std::max(0.0, w[c]) / sum * 255;
            q[c] = int(std::floor(share[c]));
            total += q[c];
        }
        std::stable_sort(rank, rank + 4, [&](int x, int y) {
            double fx = share[x] - q[x], fy = share[y] - q[y];
            return fx != fy ? fx > fy : w[x] > w[y];
        });
        for (int k = 0; k < 255 - total && k < 4; ++k)
            ++q[rank[k]];
        for (int c = 0; c < 4; ++c)
            out[i * 4 + size_t(c)] = uint8_t(q[c]);
    }
    return out;
}

// What one accessor codes to, before accessors of one layout are put in one view.
struct Piece {
    std::vector<uint8_t> input, decoded; // input empty: the decoded bytes themselves
    size_t count = 0, stride = 0;
    std::string filter, mode;
    int target = 0;
    bool vertex = false;
};

struct Coded {
    Piece piece;
    int component_type = TINYGLTF_COMPONENT_TYPE_FLOAT;
    bool normalized = false;
};

Piece piece(std::vector<uint8_t> input, std::vector<uint8_t> decoded, size_t count, size_t stride,
            const char* filter, const char* mode, int target, bool vertex) {
    assert(decoded.size() == count * stride);
    return Piece{std::move(input), std::move(decoded), count, stride, filter, mode, target, vertex};
}

// Values of n components through the exponential filter at `bits` of mantissa: false (out
// untouched) when a value would decode to infinity (a mantissa rounded up past FLT_MAX).
bool exponential_piece(const std::vector<double>& v, int n, int bits, int target, bool vertex,
                       Piece& out) {
    const size_t count = v.size() / size_t(n), stride = size_t(n) * 4;
    std::vector<float> f = to_float(v);
    // The filter takes each vector's largest exponent, and frexp gives 0 for 0: a zero
    // component would coarsen its vector to steps of 2^(1 - bits). FLT_MIN has the smallest
    // exponent and still codes as 0.
    for (float& x : f)
        if (x == 0) x = std::numeric_limits<float>::min();
    std::vector<uint8_t> in(count * stride);
    meshopt_encodeFilterExp(in.data(), count, stride, bits, f.data());
    std::vector<uint8_t> decoded = in; // what a decoder gets back
    meshopt_decodeFilterExp(decoded.data(), count, stride);
    for (size_t i = 0; i < count * size_t(n); ++i) {
        float x;
        std::memcpy(&x, &decoded[i * 4], 4);
        if (!std::isfinite(x)) return false;
    }
    out = piece(std::move(in), std::move(decoded), count, stride, "EXPONENTIAL", "ATTRIBUTES",
                target, vertex);
    return true;
}

// The accessor's elements as they are (in their componentType, of at most 16 bits when
// integers, so that the float round trip is exact), each padded to a multiple of 4 bytes.
Coded lossless(const tinygltf::Accessor& a, const std::vector<double>& v, int target, bool vertex) {
    size_t elem = component_size(a.componentType) * size_t(type_components(a.type));
    size_t stride = (elem + 3) / 4 * 4;
    std::vector<double> stored;
    std::vector<uint8_t> packed =
        pack_components(to_float(v), a.componentType, a.normalized, stored);
    std::vector<uint8_t> bytes(a.count * stride, 0);
    for (size_t i = 0; i < a.count; ++i)
        std::memcpy(&bytes[i * stride], &packed[i * elem], elem);
    return Coded{piece({}, std::move(bytes), a.count, stride, "NONE", "ATTRIBUTES", target, vertex),
                 a.componentType, a.normalized};
}

// What a view's EXT_meshopt_compression object and the fallback range add to the JSON, about.
constexpr size_t kMeshoptViewJsonBytes = 140;
// Less saved than this in a whole file does not pay for making every player load a meshopt
// decoder (a mesh cache's key times alone: some hundred bytes).
constexpr size_t kMeshoptLeastSaving = 512;

struct Group {
    std::string filter, mode;
    size_t stride = 0, count = 0;
    int target = 0;
    bool vertex = false;
    std::vector<uint8_t> input, decoded;              // input empty: decoded is the encoder's input
    std::vector<std::pair<size_t, size_t>> accessors; // accessor, byte offset in the view
    size_t coded = 0;
};

// Accessors of one layout share a view: one EXT_meshopt_compression object each would make
// the JSON most of a character's file, and the codec codes them as one run. A view whose
// coded bytes and extension object are no smaller than its plain bytes stays plain.
void add_views(Doc& d, std::vector<std::pair<size_t, Piece>>& pieces) {
    using Key = std::tuple<std::string, std::string, size_t, int, bool>;
    std::map<Key, Group> groups;
    for (size_t i = 0; i < pieces.size(); ++i) {
        Piece& q = pieces[i].second;
        // Not indices: the index codec predicts each new vertex as the next unseen one, which
        // a second primitive's indices, starting again from 0, are not (2.9x the bytes).
        std::string mode = q.mode == "ATTRIBUTES" ? q.mode : q.mode + std::to_string(i);
        Group& g = groups[Key(q.filter, mode, q.stride, q.target, q.vertex)];
        if (g.accessors.empty()) g.filter = q.filter, g.mode = q.mode, g.stride = q.stride;
        g.target = q.target, g.vertex = q.vertex;
        g.accessors.emplace_back(pieces[i].first, g.decoded.size());
        // The filter is in the key: a group's pieces all have filtered input, or none has.
        g.input.insert(g.input.end(), q.input.begin(), q.input.end());
        g.decoded.insert(g.decoded.end(), q.decoded.begin(), q.decoded.end());
        g.count += q.count;
        q = Piece();
    }
    size_t saving = 0;
    for (auto& kv : groups) {
        Group& g = kv.second;
        std::vector<uint8_t> coded;
        append_meshopt_view(MeshoptView{g.input, g.count, g.stride, g.filter, g.mode, {}},
                            g.decoded.data(), coded);
        g.coded = coded.size() + kMeshoptViewJsonBytes;
        saving += g.coded < g.decoded.size() ? g.decoded.size() - g.coded : 0;
    }
    for (auto& kv : groups) {
        Group& g = kv.second;
        int view = -1;
        if (saving >= kMeshoptLeastSaving && g.coded < g.decoded.size()) {
            view = add_meshopt_view(d, std::move(g.input), std::move(g.decoded), g.count, g.stride,
                                    g.filter.c_str(), g.mode.c_str(), g.target, g.vertex);
        } else {
            view = add_pending_view(d, std::move(g.decoded), g.target);
            if (g.vertex) d.model.bufferViews[size_t(view)].byteStride = int(g.stride);
        }
        for (const auto& a : g.accessors) {
            d.model.accessors[a.first].bufferView = view;
            d.model.accessors[a.first].byteOffset = a.second;
        }
    }
}

} // namespace

std::vector<unsigned> cache_fetch_order(std::vector<unsigned>& indices, size_t V, size_t& unique) {
    meshopt_optimizeVertexCache(indices.data(), indices.data(), indices.size(), V);
    std::vector<unsigned> remap(V);
    unique = meshopt_optimizeVertexFetchRemap(remap.data(), indices.data(), indices.size(), V);
    for (unsigned& i : indices)
        i = remap[i];
    return remap;
}

double scene_position_grid(const Doc& d, int bits) {
    double extent = 0;
    for (const auto& mesh : d.model.meshes)
        for (const auto& pr : mesh.primitives) {
            auto it = pr.attributes.find("POSITION");
            if (it == pr.attributes.end() || it->second < 0 ||
                size_t(it->second) >= d.model.accessors.size())
                continue;
            const tinygltf::Accessor& a = d.model.accessors[size_t(it->second)];
            if (a.minValues.size() == 3 && a.maxValues.size() == 3)
                for (int c = 0; c < 3; ++c)
                    extent = std::max(extent, a.maxValues[size_t(c)] - a.minValues[size_t(c)]);
        }
    return extent / std::ldexp(1.0, bits);
}

void code_base_positions(Doc& d, const ScenePrecision& p, Prim& r, std::vector<int>& uses) {
    std::vector<double> v(r.base.begin(), r.base.end());
    Piece q;
    if (!exponential_piece(v, 3, exp_bits_for_grid(v, scene_position_grid(d, p.position_bits)),
                           TINYGLTF_TARGET_ARRAY_BUFFER, true, q))
        return; // stays plain, as it is
    std::vector<double> stored(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
        std::memcpy(&r.base[i], &q.decoded[i * 4], 4);
        stored[i] = r.base[i];
    }
    tinygltf::Primitive& pr = d.model.meshes[r.mesh].primitives[r.prim];
    tinygltf::Accessor a = d.model.accessors[size_t(pr.attributes.at("POSITION"))];
    a.bufferView =
        add_meshopt_view(d, std::move(q.input), std::move(q.decoded), r.V, 12, "EXPONENTIAL",
                         "ATTRIBUTES", TINYGLTF_TARGET_ARRAY_BUFFER, true);
    a.byteOffset = 0;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.normalized = false;
    a.sparse = decltype(a.sparse)();
    set_min_max(a, stored, 3);
    pr.attributes["POSITION"] = replace_accessor(d, uses, pr.attributes["POSITION"], a);
}

void compress_scene(Doc& d, const EncodeOptions& o, const std::vector<int>& uses, bool everything) {
    tinygltf::Model& m = d.model;
    const ScenePrecision& p = o.scene_precision;
    std::vector<Kind> kinds = classify(m, everything);
    bool quantized = false;

    // Vertex order: a primitive that owns its accessors is reordered for the vertex cache, then
    // for fetch (both codecs code neighbours against each other); unused vertices go.
    std::map<int, std::vector<unsigned>> remap; // accessor -> old vertex -> new (~0: dropped)
    std::map<int, size_t> new_count;
    for (size_t mi = 0; mi < m.meshes.size() && p.reorder; ++mi)
        for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); ++pi) {
            tinygltf::Primitive& pr = m.meshes[mi].primitives[pi];
            if (!scene_primitive(pr) || pr.mode != kModeTriangles || pr.indices < 0 ||
                uses[size_t(pr.indices)] != 1 || kinds[size_t(pr.indices)] != Kind::indices)
                continue;
            auto pos = pr.attributes.find("POSITION");
            if (pos == pr.attributes.end()) continue;
            size_t V = m.accessors[size_t(pos->second)].count;
            bool owned = true;
            for (const auto& kv : pr.attributes) {
                Kind k = kinds[size_t(kv.second)];
                owned = owned && uses[size_t(kv.second)] == 1 && k != Kind::keep &&
                        m.accessors[size_t(kv.second)].count == V &&
                        m.accessors[size_t(kv.second)].bufferView >= 0 &&
                        !m.accessors[size_t(kv.second)].sparse.isSparse &&
                        !d.meshopt.count(m.accessors[size_t(kv.second)].bufferView);
            }
            const tinygltf::Accessor& ia = m.accessors[size_t(pr.indices)];
            if (!owned || ia.count % 3 || ia.sparse.isSparse || ia.bufferView < 0 ||
                d.meshopt.count(ia.bufferView))
                continue;
            std::string w = prim_name(mi, pi) + ".indices";
            std::vector<double> iv = read_accessor(d, pr.indices, w, TINYGLTF_TYPE_SCALAR);
            std::vector<unsigned> idx(iv.size());
            bool in_range = true;
            for (size_t i = 0; i < iv.size(); ++i)
                idx[i] = unsigned(iv[i]), in_range = in_range && iv[i] < double(V);
            if (!in_range) continue;
            size_t unique = 0;
            std::vector<unsigned> r = cache_fetch_order(idx, V, unique);
            for (const auto& kv : pr.attributes)
                remap[kv.second] = r, new_count[kv.second] = unique;
            // The indices, already remapped, are coded below from this copy.
            std::vector<uint8_t> bytes(idx.size() * 4);
            std::memcpy(bytes.data(), idx.data(), bytes.size());
            tinygltf::Accessor a = ia;
            a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
            a.normalized = false;
            a.byteOffset = 0;
            a.bufferView = add_pending_view(d, std::move(bytes), 0);
            m.accessors[size_t(pr.indices)] = a;
        }

    // Positions share one grid over every mesh's extent, as gltfpack's -vp does (all meshes
    // are quantized with one transform there); each is stored no coarser than that grid.
    const double position_grid = scene_position_grid(d, p.position_bits);
    std::vector<std::pair<size_t, Piece>> pieces; // accessor, what it codes to
    size_t held = 0;
    for (size_t ai = 0; ai < m.accessors.size(); ++ai) {
        Kind k = kinds[ai];
        tinygltf::Accessor& a = m.accessors[ai];
        if (k == Kind::none || k == Kind::keep || a.bufferView < 0 || a.sparse.isSparse ||
            d.meshopt.count(a.bufferView))
            continue;
        const bool is_float = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
        const int n = type_components(a.type);
        // Matrices of small integers have padded columns; 32-bit integers do not survive the
        // float round trip of lossless(): both rare, both left as they are.
        const bool matrix = a.type == TINYGLTF_TYPE_MAT2 || a.type == TINYGLTF_TYPE_MAT3 ||
                            a.type == TINYGLTF_TYPE_MAT4;
        if (k != Kind::indices && !is_float && (matrix || component_size(a.componentType) > 2))
            continue;
        std::string w = "accessors[" + std::to_string(ai) + "]";
        // What it codes to is held until the views are made, besides its values as doubles.
        check_budget(d, double(held) + double(a.count) * n * (sizeof(double) + 8), w);
        std::vector<double> v = read_accessor(d, int(ai), w, -1);
        auto r = remap.find(int(ai));
        if (r != remap.end()) {
            std::vector<double> moved(new_count[int(ai)] * size_t(n));
            for (size_t i = 0; i < a.count; ++i)
                if (r->second[i] != ~0u)
                    std::copy_n(&v[i * size_t(n)], n, &moved[r->second[i] * size_t(n)]);
            v = std::move(moved);
            a.count = new_count[int(ai)];
        }
        const size_t count = a.count;
        const bool vertex = k <= Kind::attribute;
        const int target = vertex ? TINYGLTF_TARGET_ARRAY_BUFFER : 0;
        Coded c;
        auto exponential = [&](int bits) {
            Coded e{Piece(), TINYGLTF_COMPONENT_TYPE_FLOAT, false};
            // Rounding the mantissa up can carry a value near FLT_MAX past it: then as it is.
            if (!exponential_piece(v, n, bits, target, vertex, e.piece))
                return lossless(a, v, target, vertex);
            return e;
        };
        if (k == Kind::indices) {
            size_t top = 0;
            for (double x : v)
                top = std::max(top, size_t(x));
            size_t stride = top < 65536 ? 2 : 4;
            std::vector<uint8_t> bytes(count * stride);
            for (size_t i = 0; i < count; ++i) {
                uint32_t x = uint32_t(v[i]);
                std::memcpy(&bytes[i * stride], &x, stride);
            }
            bool triangles = count % 3 == 0;
            for (const auto& mesh : m.meshes)
                for (const auto& pr : mesh.primitives)
                    if (pr.indices == int(ai)) triangles = triangles && pr.mode == kModeTriangles;
            c.piece = piece({}, std::move(bytes), count, stride, "NONE",
                            triangles ? "TRIANGLES" : "INDICES",
                            TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, false);
            c.component_type = stride == 2 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                           : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        } else if (!is_float) {
            // Joints, and what an input had quantized already: as they are.
            c = lossless(a, v, target, vertex);
        } else if (k == Kind::position && is_float && n == 3) {
            c = exponential(exp_bits_for_grid(v, position_grid));
        } else if ((k == Kind::normal && n == 3) || (k == Kind::tangent && n == 4)) {
            c = Coded{piece({}, unit_vectors(v, n, count, p.normal_bits), count, 4, "NONE",
                            "ATTRIBUTES", target, true),
                      TINYGLTF_COMPONENT_TYPE_BYTE, true};
            quantized = true;
        } else if ((k == Kind::texcoord || k == Kind::color) && in_unit_range(v)) {
            size_t stride = (size_t(n) * 2 + 3) / 4 * 4;
            c = Coded{piece({},
                            unit_grid(v, n, k == Kind::texcoord ? p.texcoord_bits : p.color_bits,
                                      stride, count),
                            count, stride, "NONE", "ATTRIBUTES", target, true),
                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, true};
        } else if (k == Kind::texcoord || k == Kind::color) {
            c = exponential(exp_bits_for_grid(
                v, grid_of(v, n, k == Kind::texcoord ? p.texcoord_bits : p.color_bits)));
        } else if (k == Kind::weights && n == 4) {
            c = Coded{
                piece({}, unit_weights(v, count), count, 4, "NONE", "ATTRIBUTES", target, true),
                TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true};
        } else if (k == Kind::rotation && n == 4) {
            c = exponential(p.rotation_bits);
        } else if (k == Kind::vector && is_float) {
            c = exponential(p.vector_bits);
        } else if (k == Kind::morph_weights && is_float) {
            c = exponential(p.morph_weight_bits);
        } else {
            c = lossless(a, v, target, vertex); // matrices, times, the rest: exactly
        }
        a.componentType = c.component_type;
        a.normalized = c.normalized;
        if (!a.minValues.empty() || k == Kind::position) {
            // min and max of what a decoder reads back, in stored units
            const Piece& q = c.piece;
            size_t cs = component_size(a.componentType);
            std::vector<double> stored(count * size_t(n));
            for (size_t e = 0; e < count; ++e)
                for (int j = 0; j < n; ++j)
                    stored[e * size_t(n) + size_t(j)] = read_component(
                        &q.decoded[e * q.stride + size_t(j) * cs], a.componentType, false);
            set_min_max(a, stored, n);
        }
        held += c.piece.decoded.size() + c.piece.input.size();
        pieces.emplace_back(ai, std::move(c.piece));
    }
    add_views(d, pieces);
    if (quantized) {
        add_unique(m.extensionsUsed, "KHR_mesh_quantization");
        add_unique(m.extensionsRequired, "KHR_mesh_quantization");
    }
}

} // namespace hdmc::gltf::detail
