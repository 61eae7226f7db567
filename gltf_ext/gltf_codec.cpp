// EXT_hdmc_morph_compression: compressing and decompressing glTF morph targets (`hdmc encode`,
// `decode`, `info`). The document comes checked from gltf_doc.cpp and goes out through
// gltf_assemble.cpp; this file decides what each primitive becomes.

#include "gltf_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <map>
#include <memory>
#include <set>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "draco_io.h"
#include "gltf_doc.h"

namespace hdmc::gltf {

const char* const kExtensionName = "EXT_hdmc_morph_compression";

EncodeOptions::EncodeOptions() {
    hdmc_encode_options_default(&codec);
}

using namespace detail;

void decode_morph_stream(std::vector<float>& deltas, const uint8_t* stream, size_t size,
                         const float* base, size_t vertex_count, size_t target_count,
                         const std::string& where) {
    hdmc_decoder* dec = nullptr;
    hdmc_result res = hdmc_decoder_create(&dec, stream, size);
    if (res != HDMC_OK) throw Error(where + ": " + hdmc_result_message(res));
    const hdmc_stream_info* info = hdmc_decoder_info(dec);
    if (info->vertex_count != vertex_count || info->frame_count != target_count + 1) {
        hdmc_decoder_destroy(dec);
        throw Error(where + ": the stream has " + std::to_string(info->frame_count) +
                    " frames of " + std::to_string(info->vertex_count) + " vertices, expected " +
                    std::to_string(target_count + 1) + " of " + std::to_string(vertex_count));
    }
    size_t n = vertex_count * 3;
    deltas.assign(target_count * n, 0.0f);
    std::vector<float> frame(n), first;
    if (!base) { // a delta stream: its targets are relative to its own frame 0
        first.resize(n);
        res = hdmc_decoder_decode_frame(dec, 0, first.data(), n);
        base = first.data();
    }
    for (size_t t = 0; t < target_count && res == HDMC_OK; ++t) {
        res = hdmc_decoder_decode_frame(dec, uint32_t(t + 1), frame.data(), n);
        for (size_t i = 0; i < n && res == HDMC_OK; ++i)
            deltas[t * n + i] = frame[i] - base[i];
    }
    hdmc_decoder_destroy(dec);
    if (res != HDMC_OK) throw Error(where + ": " + hdmc_result_message(res));
}

namespace {
constexpr double kStreamBytesPerVertexFrame = 2;
} // namespace

std::vector<uint8_t> detail::encode_stream(const Doc& d, const std::vector<float>& frames, size_t V,
                                           size_t F, const std::vector<uint32_t>& indices,
                                           size_t triangles, const hdmc_encode_options& c,
                                           std::vector<float>& recon, const std::string& where) {
    const size_t bound = hdmc_encode_bound(V, F, triangles);
    std::unique_ptr<uint8_t[]> stream(new uint8_t[bound]);
    recon.resize(frames.size());
    size_t written = 0;
    hdmc_result res =
        hdmc_encode(stream.get(), bound, &written, frames.data(), V, F,
                    triangles ? indices.data() : nullptr, triangles, &c, recon.data(), nullptr);
    if (res != HDMC_OK) d.fail(where + ": " + hdmc_result_message(res));
    // A stream over its estimate was counted short: the excess is checked before it is copied
    // (and before any later allocation that the estimate would have refused).
    double estimate = double(V) * double(F) * kStreamBytesPerVertexFrame;
    if (double(written) > estimate) check_budget(d, 3 * (double(written) - estimate), where);
    return std::vector<uint8_t>(stream.get(), stream.get() + written);
}

double detail::encode_bytes(size_t V, size_t F, size_t triangles, const hdmc_encode_options& c,
                            size_t candidates, bool reordered) {
    // The frames (and their reordered copy), the best and the current candidate's
    // reconstruction, libhdmc's own memory, and the stream three times while it is made (grown
    // by libhdmc, copied to the destination, then to its vector) besides the best one so far.
    // A stream's size is known only once made: it is counted at kStreamBytesPerVertexFrame,
    // which streams of data a file can hold stay under (best mode's take a few bits; BASE's of
    // identical frames 1.3 bytes); encode_stream checks the real size when it has it.
    double frame_floats = double(V) * double(F) * 3 * sizeof(float);
    double stream = double(V) * double(F) * kStreamBytesPerVertexFrame;
    return frame_floats * (1 + (reordered ? 1 : 0) + (candidates > 1 ? 2 : 1)) +
           stream * (candidates > 1 ? 4 : 3) + double(hdmc_encoder_memory(V, F, triangles, &c));
}

namespace {

// A primitive's stream codes frame 0 and the triangles anyway, so it supplies them (nothing
// stored twice; a non-indexed primitive gets an indices accessor). Not with a fallback, which
// must play without the extension. The other attributes then go with EXT_meshopt_compression:
// Draco could code them better, but its Edgebreaker cannot code triangles without POSITION, so a
// Draco base would hold frame 0 and the triangles a second time (docs/RESULTS.md, "Whole file").
bool takes_stream_base(const Doc& d, const Prim& r, const EncodeOptions& o) {
    const bool only_position = d.model.meshes[r.mesh].primitives[r.prim].attributes.size() == 1;
    return o.draco_base && o.base_in_stream && !o.fallback && !r.draco && !r.indices.empty() &&
           (only_position || o.meshopt_attributes);
}

// The bounding box of every frame of a mesh's primitives, grown one primitive at a time.
struct Box {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    void add(const std::vector<float>& p) {
        for (size_t i = 0; i < p.size(); ++i) {
            lo[i % 3] = std::min(lo[i % 3], double(p[i]));
            hi[i % 3] = std::max(hi[i % 3], double(p[i]));
        }
    }
    double diagonal() const {
        double s = 0;
        for (int a = 0; a < 3; ++a)
            s += hi[a] >= lo[a] ? (hi[a] - lo[a]) * (hi[a] - lo[a]) : 0;
        return std::sqrt(s);
    }
};

struct Progress {
    const EncodeOptions& o;
    size_t done = 0, total = 0;
};

int progress_relay(void* user, size_t done, size_t) {
    Progress* p = static_cast<Progress*>(user);
    if (p->o.codec.progress)
        return p->o.codec.progress(p->o.codec.progress_user, p->done + done, p->total);
    return 1;
}

// Encodes frames with the requested structure, or the smallest of all structures.
// Best mode predicts along the primitive's triangles, so its streams carry them (traversal
// coded, a few bits per triangle); paper-mode streams carry none.
std::vector<uint8_t> encode_frames(const std::vector<float>& frames, size_t V, size_t F,
                                   const std::vector<uint32_t>& indices, double step,
                                   const EncodeOptions& o, Progress& progress,
                                   std::vector<float>& recon, hdmc_structure& chosen,
                                   const std::string& where, const Doc& d, bool carry_triangles) {
    std::vector<hdmc_structure> candidates;
    if (o.auto_structure)
        candidates = {HDMC_STRUCTURE_IPP, HDMC_STRUCTURE_IBP, HDMC_STRUCTURE_LTR,
                      HDMC_STRUCTURE_HMOCC, HDMC_STRUCTURE_BASE};
    else
        candidates = {o.codec.structure};
    const size_t T = carry_triangles ? indices.size() / 3 : 0;
    std::vector<uint8_t> best;
    std::vector<float> r;
    for (hdmc_structure s : candidates) {
        hdmc_encode_options c = o.codec;
        c.step = step;
        c.structure = s;
        c.progress = progress_relay;
        c.progress_user = &progress;
        std::vector<uint8_t> stream = encode_stream(d, frames, V, F, indices, T, c, r, where);
        progress.done += F;
        if (best.empty() || stream.size() < best.size()) {
            best.swap(stream);
            recon.swap(r); // the loser's buffer takes the next candidate
            chosen = s;
        }
    }
    return best;
}

// Replaces the primitive's base with a KHR_draco_mesh_compression one; sets order to the decoded
// point -> input vertex map and updates r (base, V, indices) to the decoded mesh. Returns false,
// with why and the primitive untouched, when Draco cannot code it.
bool make_draco_base(Doc& d, Prim& r, const EncodeOptions& o, std::vector<int>& uses,
                     std::vector<uint32_t>& order, std::string& why) {
    tinygltf::Model& m = d.model;
    tinygltf::Primitive& pr = m.meshes[r.mesh].primitives[r.prim];
    std::vector<detail::DracoAttribute> attrs;
    for (const auto& kv : pr.attributes) {
        const tinygltf::Accessor& a =
            accessor_at(d, kv.second, r.where + ".attributes." + kv.first);
        detail::DracoAttribute da;
        da.name = kv.first;
        da.components = type_components(a.type);
        if (a.count != r.V)
            d.fail(r.where + ".attributes." + kv.first + ": " + std::to_string(a.count) +
                   " vertices, POSITION has " + std::to_string(r.V));
        da.values = to_float(read_accessor(d, kv.second, r.where + ".attributes." + kv.first, -1));
        da.integer = kv.first.compare(0, 7, "JOINTS_") == 0;
        da.bits = da.integer                                 ? 0
                  : kv.first == "POSITION"                   ? o.draco_position_bits
                  : kv.first == "NORMAL"                     ? o.draco_normal_bits
                  : kv.first.compare(0, 9, "TEXCOORD_") == 0 ? o.draco_texcoord_bits
                                                             : o.draco_generic_bits;
        attrs.push_back(std::move(da));
    }
    detail::DracoEncoded enc;
    if (!detail::draco_encode(attrs, r.V, r.indices.data(), r.indices.size() / 3, true, 0, true,
                              true, o.limits.max_memory, enc, why))
        return false;
    // Attribute accessors describe the decoded data: count, float (integers for joints), min/max.
    for (auto& kv : pr.attributes) {
        const tinygltf::Accessor& old = m.accessors[size_t(kv.second)];
        tinygltf::Accessor a;
        a.type = old.type;
        a.name = old.name;
        a.count = enc.decoded.point_count;
        bool joints = kv.first.compare(0, 7, "JOINTS_") == 0;
        a.componentType =
            joints ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.normalized = false;
        a.bufferView = -1;
        if (kv.first == "POSITION") {
            std::vector<float>& dv = enc.decoded.attributes[enc.ids["POSITION"]];
            set_min_max(a, std::vector<double>(dv.begin(), dv.end()), 3);
        }
        kv.second = replace_accessor(d, uses, kv.second, a);
    }
    tinygltf::Accessor ia;
    ia.type = TINYGLTF_TYPE_SCALAR;
    ia.count = enc.decoded.indices.size();
    ia.componentType = enc.decoded.point_count <= 65535 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                                        : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    ia.bufferView = -1;
    pr.indices = replace_accessor(d, uses, pr.indices, ia);
    tinygltf::Value::Object ext, ids;
    ext["bufferView"] = tinygltf::Value(add_pending_view(d, enc.bytes, 0));
    for (const auto& kv : enc.ids)
        ids[kv.first] = tinygltf::Value(kv.second);
    ext["attributes"] = tinygltf::Value(ids);
    pr.extensions[kDracoExtension] = tinygltf::Value(ext);
    add_unique(m.extensionsUsed, kDracoExtension);
    add_unique(m.extensionsRequired, kDracoExtension);
    r.V = enc.decoded.point_count;
    r.base = enc.decoded.attributes[enc.ids["POSITION"]];
    r.indices = enc.decoded.indices;
    r.draco = true;
    for (const char* name : kStreamAttributes) {
        auto id = enc.ids.find(name);
        if (id == enc.ids.end()) continue;
        const std::vector<float>& v = enc.decoded.attributes[id->second];
        r.base_attributes[name] = xyz_of(v.data(), r.V, r.V ? v.size() / r.V : 0);
    }
    order = std::move(enc.point_to_vertex);
    return true;
}

// Accessor `index` with its elements in `order` (new element i = old order[i]), as plain data;
// bounds: with min and max (else only when it had them).
tinygltf::Accessor permuted(Doc& d, int index, const std::vector<uint32_t>& order,
                            const std::string& where, bool bounds) {
    const tinygltf::Accessor old = d.model.accessors[size_t(index)];
    int n = type_components(old.type);
    std::vector<double> v = read_accessor(d, index, where, -1);
    std::vector<float> p(order.size() * size_t(n));
    for (size_t i = 0; i < order.size(); ++i)
        for (int c = 0; c < n; ++c)
            p[i * size_t(n) + size_t(c)] = float(v[order[i] * size_t(n) + size_t(c)]);
    tinygltf::Accessor a = old;
    a.count = order.size();
    a.sparse = decltype(a.sparse)();
    a.byteOffset = 0;
    std::vector<double> stored;
    a.bufferView = add_pending_view(d, pack_components(p, a.componentType, a.normalized, stored),
                                    TINYGLTF_TARGET_ARRAY_BUFFER);
    if (bounds || !old.minValues.empty()) set_min_max(a, stored, n);
    return a;
}

// Non-POSITION targets (NORMAL, TANGENT) of a reordered base follow the new order.
void permute_other_targets(Doc& d, Prim& r, const std::vector<uint32_t>& order,
                           std::vector<int>& uses) {
    tinygltf::Primitive& pr = d.model.meshes[r.mesh].primitives[r.prim];
    for (size_t t = 0; t < pr.targets.size(); ++t)
        for (auto& kv : pr.targets[t]) {
            if (kv.first == "POSITION") continue;
            std::string w = r.where + ".targets[" + std::to_string(t) + "]." + kv.first;
            kv.second =
                replace_accessor(d, uses, kv.second, permuted(d, kv.second, order, w, true));
        }
}

void supply_base(Doc& d, Prim& r, std::vector<int>& uses, bool plain);

// Whether r's POSITION is in an input's meshopt view that accessors other than r's POSITION
// and its targets (which its streams replace) also read.
bool base_view_shared(const Doc& d, const Prim& r) {
    const tinygltf::Primitive& pr = d.model.meshes[r.mesh].primitives[r.prim];
    const int position = pr.attributes.at("POSITION");
    const int view = d.model.accessors[size_t(position)].bufferView;
    if (view < 0 || !d.meshopt.count(view) || d.meshopt.at(view).coded.empty()) return false;
    std::set<int> own = {position};
    for (const auto& t : pr.targets)
        for (const auto& kv : t)
            own.insert(kv.second);
    for (size_t a = 0; a < d.model.accessors.size(); ++a)
        if (d.model.accessors[a].bufferView == view && !own.count(int(a))) return true;
    return false;
}

// A base the file keeps, in vertex cache then fetch order (what the meshopt codecs code best):
// the attributes, r.base and r.indices (triangles reordered too); order receives new vertex ->
// input vertex. Nothing changes when some vertex is unused (the order would drop it).
void reorder_base(Doc& d, Prim& r, std::vector<int>& uses, std::vector<uint32_t>& order) {
    std::vector<unsigned> idx(r.indices.begin(), r.indices.end());
    size_t unique = 0;
    std::vector<unsigned> remap = cache_fetch_order(idx, r.V, unique);
    if (unique != r.V) return;
    order.assign(r.V, 0);
    for (size_t v = 0; v < r.V; ++v)
        order[remap[v]] = uint32_t(v);
    r.indices.assign(idx.begin(), idx.end());
    std::vector<float> base(r.V * 3);
    for (size_t v = 0; v < r.V; ++v)
        std::copy_n(&r.base[order[v] * 3], 3, &base[v * 3]);
    r.base = std::move(base);
    tinygltf::Primitive& pr = d.model.meshes[r.mesh].primitives[r.prim];
    for (auto& kv : pr.attributes)
        if (kv.first != "POSITION")
            kv.second = replace_accessor(
                d, uses, kv.second,
                permuted(d, kv.second, order, r.where + ".attributes." + kv.first, false));
    supply_base(d, r, uses, true);
    permute_other_targets(d, r, order, uses);
}

// The primitive's POSITION and indices accessors for r.base and r.indices: plain data, or
// (plain == false) without bufferView, the stream supplying them (min/max still describe the
// positions). A shared accessor is copied first.
void supply_base(Doc& d, Prim& r, std::vector<int>& uses, bool plain) {
    tinygltf::Model& m = d.model;
    tinygltf::Primitive& pr = m.meshes[r.mesh].primitives[r.prim];
    auto own = [&](int& index) -> tinygltf::Accessor& {
        if (uses[size_t(index)] > 1) {
            --uses[size_t(index)];
            m.accessors.push_back(m.accessors[size_t(index)]);
            uses.push_back(1);
            index = int(m.accessors.size() - 1);
        }
        tinygltf::Accessor& a = m.accessors[size_t(index)];
        a.byteOffset = 0;
        a.sparse = decltype(a.sparse)();
        a.bufferView = -1;
        return a;
    };
    if (pr.indices < 0) { // a non-indexed primitive gets the indices 0, 1, 2 ... it implies
        m.accessors.push_back(tinygltf::Accessor());
        m.accessors.back().type = TINYGLTF_TYPE_SCALAR;
        uses.push_back(1);
        pr.indices = int(m.accessors.size() - 1);
    }
    tinygltf::Accessor& pa = own(pr.attributes["POSITION"]);
    pa.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    pa.normalized = false;
    std::vector<double> stored;
    std::vector<uint8_t> pos = pack_components(r.base, pa.componentType, false, stored);
    set_min_max(pa, stored, 3);
    if (plain) pa.bufferView = add_pending_view(d, std::move(pos), TINYGLTF_TARGET_ARRAY_BUFFER);
    tinygltf::Accessor& ia = own(pr.indices);
    bool small = r.V <= 65535;
    ia.componentType =
        small ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    ia.count = r.indices.size();
    ia.minValues.clear();
    ia.maxValues.clear();
    if (plain) {
        std::vector<uint8_t> b(r.indices.size() * (small ? 2 : 4));
        for (size_t i = 0; i < r.indices.size(); ++i) {
            uint32_t x = r.indices[i];
            std::memcpy(&b[i * (small ? 2 : 4)], &x, small ? 2 : 4); // little-endian low bytes
        }
        ia.bufferView = add_pending_view(d, std::move(b), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
}

// A mesh cache keys one frame at a time, so its `weights` output is frames x targets floats of
// which one per key is non-zero: it grows with the square of the frame count. Rewritten as a
// sparse accessor over zeros (core glTF, same values exactly) when that is smaller.
void sparsify_weights(Doc& d, std::vector<int>& uses) {
    tinygltf::Model& m = d.model;
    for (size_t ai = 0; ai < m.animations.size(); ++ai) {
        tinygltf::Animation& an = m.animations[ai];
        for (const tinygltf::AnimationChannel& ch : an.channels) {
            if (ch.target_path != "weights") continue;
            // load_doc checked the sampler and accessor indices.
            int out = an.samplers[size_t(ch.sampler)].output;
            const tinygltf::Accessor& a = m.accessors[size_t(out)];
            if (a.sparse.isSparse || a.bufferView < 0 || a.type != TINYGLTF_TYPE_SCALAR ||
                a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || a.normalized)
                continue;
            std::string w = "animations[" + std::to_string(ai) + "].samplers[" +
                            std::to_string(ch.sampler) + "].output";
            std::vector<double> v = read_accessor(d, out, w, TINYGLTF_TYPE_SCALAR);
            std::vector<uint32_t> at;
            for (size_t i = 0; i < v.size(); ++i)
                if (v[i] != 0) at.push_back(uint32_t(i));
            int ict = v.size() <= 256     ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE
                      : v.size() <= 65536 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                          : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
            size_t isize = component_size(ict);
            if (at.empty() || at.size() * (isize + 4) + 8 >= v.size() * 4) continue;
            std::vector<uint8_t> idx(at.size() * isize), val(at.size() * 4);
            for (size_t k = 0; k < at.size(); ++k) {
                std::memcpy(&idx[k * isize], &at[k], isize); // little-endian low bytes
                float f = float(v[at[k]]);
                std::memcpy(&val[k * 4], &f, 4);
            }
            while (idx.size() % 4)
                idx.push_back(0); // the values view starts 4-aligned
            tinygltf::Accessor sa = a;
            sa.bufferView = -1;
            sa.byteOffset = 0;
            sa.sparse.isSparse = true;
            sa.sparse.count = int(at.size());
            sa.sparse.indices.componentType = ict;
            sa.sparse.indices.byteOffset = 0;
            sa.sparse.indices.bufferView = add_pending_view(d, std::move(idx), 0);
            sa.sparse.values.byteOffset = 0;
            sa.sparse.values.bufferView = add_pending_view(d, std::move(val), 0);
            an.samplers[size_t(ch.sampler)].output = replace_accessor(d, uses, out, sa);
        }
    }
}

} // namespace

FileReport detail::compress_doc(Doc& d, const EncodeOptions& o) {
    double t0 = double(clock()) / CLOCKS_PER_SEC;
    FileReport rep;
    rep.in_bytes = d.in_bytes;
    std::vector<Prim> prims = morph_prims(d);
    std::vector<int> uses = accessor_uses(d.model);
    // Streams already in the file are passed through, so they are checked as decode would.
    for (Prim& r : prims)
        if (r.hdmc) {
            std::vector<float> deltas;
            decode_prim_stream(d, r, deltas);
            decode_target_attributes(d, r, nullptr, nullptr);
        }
    Progress progress{o};
    size_t candidates = o.auto_structure ? 5 : 1;
    for (const Prim& r : prims)
        if (!r.hdmc && has_position_target(d.model.meshes[r.mesh].primitives[r.prim]))
            progress.total += (r.T + 1) * candidates;

    // Default step per mesh, so that primitives of one mesh meet without cracks. The frames are
    // read again when their primitive is coded: one primitive's frames are held at a time.
    auto coded_here = [&](const Prim& r) {
        return !r.hdmc && has_position_target(d.model.meshes[r.mesh].primitives[r.prim]);
    };
    // Before anything is read: a primitive that cannot be coded within the budget is refused
    // before its frames are read even once.
    auto check_encode_budget = [&](const Prim& r) {
        check_budget(d,
                     encode_bytes(r.V, r.T + 1, r.indices.size() / 3, o.codec, candidates,
                                  o.draco_base && !r.draco), // a Draco base or one of its own
                     r.where + ": coding " + std::to_string(r.T) + " targets of " +
                         std::to_string(r.V) + " vertices");
    };
    std::map<size_t, Box> mesh_box;
    for (const Prim& r : prims)
        if (coded_here(r)) {
            check_encode_budget(r);
            mesh_box[r.mesh].add(read_frames(d, r));
        }
    std::map<size_t, double> mesh_step;
    for (const auto& kv : mesh_box) {
        double diag = kv.second.diagonal();
        mesh_step[kv.first] = o.step > 0 ? o.step : (diag > 0 ? diag / 1000 : 1e-3);
    }

    // A stream quantizes frame 0 within (0.5 + deadzone) step: coarser than half the scene's
    // position grid, the base is the file's (EncodeOptions::fine_base).
    const double grid = scene_position_grid(d, o.scene_precision.position_bits);
    auto own_base = [&](const Prim& r) {
        return o.fine_base && o.meshopt_attributes && takes_stream_base(d, r, o) &&
               (0.5 + o.codec.deadzone) * mesh_step[r.mesh] > grid / 2;
    };

    double sum_sq = 0;
    size_t samples = 0;
    std::vector<size_t> compressed; // prims coded here
    for (size_t i = 0; i < prims.size(); ++i) {
        Prim& r = prims[i];
        if (!coded_here(r)) continue;
        const bool fine_base = own_base(r);
        const bool stream_base = takes_stream_base(d, r, o) && !fine_base;
        check_encode_budget(r);
        std::vector<float> frames = read_frames(d, r);
        std::vector<float> reordered; // frames in the Draco base's point order, when it has one
        size_t V_in = r.V;
        std::map<std::string, std::vector<float>> input_base = r.base_attributes;
        std::vector<uint32_t> order;
        // A primitive Draco cannot code (a range its float quantisation cannot hold, no proper
        // triangle, too many vertices: draco_io's check_encodable) keeps its plain base, as with
        // --raw-base: the input is valid glTF, and a plain base is a correct output that every
        // player reads, where refusing the file would fail a conversion Draco is optional to.
        std::string draco_skipped;
        // An optimised input's base in a meshopt view that other data keeps in the output (a
        // gltfpack file's one view of every mesh's positions) stays as it is, in its order:
        // coded again, it would be stored twice.
        const bool kept = fine_base && base_view_shared(d, r);
        if (fine_base && !kept) {
            if (o.scene_precision.reorder) reorder_base(d, r, uses, order);
            // The base as the file holds it: what the targets are shown on and measured with.
            code_base_positions(d, o.scene_precision, r, uses);
            if (!order.empty()) {
                reordered.resize((r.T + 1) * r.V * 3);
                for (size_t t = 0; t <= r.T; ++t)
                    for (size_t p = 0; p < r.V; ++p)
                        for (int a = 0; a < 3; ++a)
                            reordered[(t * r.V + p) * 3 + size_t(a)] =
                                frames[(t * V_in + order[p]) * 3 + size_t(a)];
            }
        }
        if (o.draco_base && !r.draco && !stream_base && !fine_base &&
            make_draco_base(d, r, o, uses, order, draco_skipped)) {
            reordered.resize((r.T + 1) * r.V * 3);
            std::copy(r.base.begin(), r.base.end(), reordered.begin());
            for (size_t t = 1; t <= r.T; ++t)
                for (size_t p = 0; p < r.V; ++p)
                    for (int a = 0; a < 3; ++a)
                        reordered[(t * r.V + p) * 3 + size_t(a)] =
                            frames[(t * V_in + order[p]) * 3 + size_t(a)];
            permute_other_targets(d, r, order, uses);
        }
        double step = mesh_step[r.mesh];
        std::vector<float> recon;
        hdmc_structure chosen = HDMC_STRUCTURE_IPP;
        // With a base of its own the stream codes every frame minus the base ("delta"): its
        // frame 0 is (all but) zeros, which cost next to nothing, instead of the base a second
        // time. The predictions between frames see the same differences either way. (frames stays
        // as read: the errors below are measured against it.)
        if (fine_base && order.empty()) reordered = frames;
        if (fine_base) // minus the base as coded, so that base + target shows the decoded frame
            for (size_t f = 0; f <= r.T; ++f)
                for (size_t k = 0; k < r.V * 3; ++k)
                    reordered[f * r.V * 3 + k] -= r.base[k];
        const std::vector<float>& coded = reordered.empty() ? frames : reordered;
        // Best mode predicts along the triangles, so its streams carry them; a stream that
        // supplies the base carries them for the loader.
        std::vector<uint8_t> stream =
            encode_frames(coded, r.V, r.T + 1, r.indices, step, o, progress, recon, chosen, r.where,
                          d, o.codec.mode == HDMC_MODE_BEST || stream_base);
        if (stream_base) {
            r.base.assign(recon.begin(), recon.begin() + long(r.V * 3));
            supply_base(d, r, uses, false);
        }
        // Targets: decoded frame minus the base the file carries.
        std::vector<float> deltas(r.V * 3);
        PrimitiveReport pr;
        pr.where = r.where;
        pr.vertices = r.V;
        pr.targets = r.T;
        pr.structure = hdmc_structure_name(chosen);
        pr.step = step;
        pr.stream_bytes = stream.size();
        pr.draco_base = r.draco;
        pr.draco_skipped = draco_skipped;
        pr.stream_base = stream_base;
        double psq = 0;
        size_t ps = 0;
        // The decoder's definition: minus the file's base, or for a delta stream its frame 0.
        const float* from = fine_base ? recon.data() : r.base.data();
        for (size_t t = 0; t < r.T; ++t) {
            const float* f = &recon[(t + 1) * r.V * 3];
            for (size_t k = 0; k < r.V * 3; ++k)
                deltas[k] = f[k] - from[k];
            if (r.target_position[t] < 0) continue; // nothing to show: the player shows the base
            pr.raw_bytes += r.V * 12;
            store_target(d, r, t, deltas.data(), o.fallback, uses);
            // Error of what a player shows (base + stored delta) against the input frame.
            for (size_t p = 0; p < r.V; ++p) {
                size_t src = order.empty() ? p : order[p];
                double e2 = 0;
                for (int a = 0; a < 3; ++a) {
                    double shown =
                        double(float(r.base[p * 3 + size_t(a)] + deltas[p * 3 + size_t(a)]));
                    double e = shown - double(frames[((t + 1) * V_in + src) * 3 + size_t(a)]);
                    e2 += e * e;
                }
                psq += e2;
                ++ps;
                pr.max_error = std::max(pr.max_error, std::sqrt(e2));
            }
        }
        pr.rms = ps ? std::sqrt(psq / double(ps)) : 0;
        sum_sq += psq;
        samples += ps;
        rep.max_error = std::max(rep.max_error, pr.max_error);
        compressed.push_back(i);
        tinygltf::Value::Object ext;
        ext["bufferView"] = tinygltf::Value(add_pending_view(d, std::move(stream), 0));
        if (stream_base) ext["base"] = tinygltf::Value(true);
        if (fine_base) ext["delta"] = tinygltf::Value(true);
        code_target_attributes(d, r, o, chosen, input_base, order, uses, pr, ext);
        d.model.meshes[r.mesh].primitives[r.prim].extensions[kExtensionName] = tinygltf::Value(ext);
        rep.primitives.push_back(pr);
    }
    if (!rep.primitives.empty()) {
        add_unique(d.model.extensionsUsed, kExtensionName);
        if (!o.fallback) add_unique(d.model.extensionsRequired, kExtensionName);
    }
    if (!rep.primitives.empty()) sparsify_weights(d, uses);
    // Placeholders of a fallback carry data; files with extensions whose references this layer
    // does not know keep their accessor numbers.
    if (!o.fallback && accessor_refs_known(d.model)) {
        std::vector<int> freed;
        for (size_t i : compressed)
            for (const char* attribute : {"POSITION", "NORMAL", "TANGENT"}) {
                std::vector<int> f = share_target_accessors(d, prims[i], attribute, uses);
                freed.insert(freed.end(), f.begin(), f.end());
            }
        remove_accessors(d, freed);
    }
    // The other attributes of stream-base primitives, and the rest of the scene; runtimes
    // without meshopt (--raw-base, --no-meshopt) and fallbacks get the rest plain. Files with
    // extensions whose accessor references this layer does not know keep the rest as it is.
    if (o.meshopt_attributes && o.draco_base && !o.fallback) {
        std::vector<int> scene_uses = accessor_uses(d.model);
        compress_scene(d, o, scene_uses, o.scene && accessor_refs_known(d.model));
    }
    rep.rms = samples ? std::sqrt(sum_sq / double(samples)) : 0;
    rep.seconds = double(clock()) / CLOCKS_PER_SEC - t0;
    return rep;
}

// ------------------------------------------------------------------------------------------------
// Public entry points

Output encode_file(const std::string& in_path, bool glb, const EncodeOptions& options) {
    Doc d = load_doc(in_path, options.limits);
    for (const auto& bv : d.model.bufferViews)
        if (bv.extensions.count("KHR_meshopt_compression"))
            d.fail("KHR_meshopt_compression is not supported (EXT_meshopt_compression is; "
                   "decompress the file with gltfpack -noq first)");
    Output out;
    out.report = compress_doc(d, options);
    out.bytes = assemble(d, glb);
    out.report.out_bytes = out.bytes.size();
    return out;
}

Output decode_file(const std::string& in_path, bool glb, const Limits& limits) {
    Doc d = load_doc(in_path, limits);
    Output out;
    out.report.in_bytes = d.in_bytes;
    std::vector<Prim> prims = morph_prims(d);
    std::vector<int> uses = accessor_uses(d.model);
    for (Prim& r : prims) {
        if (!r.hdmc) continue;
        hdmc_stream_info info;
        std::vector<float> deltas;
        // The decoded deltas, then the same again as plain target data.
        check_budget(d, 2.0 * double(r.T) * double(r.V) * 3 * sizeof(float),
                     r.where + ": decoding " + std::to_string(r.T) + " targets of " +
                         std::to_string(r.V) + " vertices");
        size_t length = prim_stream(d, r, info, deltas).second;
        PrimitiveReport pr;
        pr.where = r.where;
        pr.vertices = r.V;
        pr.targets = r.T;
        pr.structure = hdmc_structure_name(info.structure);
        pr.step = info.step;
        pr.stream_bytes = length;
        for (size_t t = 0; t < r.T; ++t)
            if (r.target_position[t] >= 0) {
                store_target(d, r, t, &deltas[t * r.V * 3], true, uses);
                pr.raw_bytes += r.V * 12;
            }
        decode_target_attributes(d, r, &uses, &pr.attributes);
        if (r.hdmc_ext.base) supply_base(d, r, uses, true);
        d.model.meshes[r.mesh].primitives[r.prim].extensions.erase(kExtensionName);
        out.report.primitives.push_back(pr);
    }
    remove_all(d.model.extensionsUsed, kExtensionName);
    remove_all(d.model.extensionsRequired, kExtensionName);
    d.meshopt.clear(); // every bufferView plain: what any loader reads without extensions
    out.bytes = assemble(d, glb);
    out.report.out_bytes = out.bytes.size();
    return out;
}

FileReport describe_file(const std::string& path, const Limits& limits) {
    Doc d = load_doc(path, limits);
    FileReport rep;
    rep.in_bytes = d.in_bytes;
    for (Prim& r : morph_prims(d)) {
        PrimitiveReport pr;
        pr.where = r.where;
        pr.vertices = r.V;
        pr.targets = r.T;
        pr.draco_base = r.draco;
        for (int acc : r.target_position)
            pr.raw_bytes += acc >= 0 ? r.V * 12 : 0;
        if (r.hdmc) {
            // Decoded as decode_file decodes them (and the NORMAL / TANGENT streams below), so
            // that info refuses what decode refuses: the header and packet framing alone do not
            // tell whether the payloads decode.
            hdmc_stream_info info;
            std::vector<float> deltas;
            size_t length = prim_stream(d, r, info, deltas).second;
            decode_target_attributes(d, r, nullptr, &pr.attributes);
            pr.structure = hdmc_structure_name(info.structure);
            pr.step = info.step;
            pr.stream_bytes = length;
        } else {
            pr.structure = "none";
            for (int acc : r.target_position)
                if (acc >= 0) {
                    const tinygltf::Accessor& a = d.model.accessors[size_t(acc)];
                    pr.stream_bytes += a.count * 3 * component_size(a.componentType);
                }
        }
        rep.primitives.push_back(pr);
    }
    return rep;
}

} // namespace hdmc::gltf
