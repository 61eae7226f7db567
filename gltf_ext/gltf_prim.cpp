// The morph primitives of a checked document: the extension objects as typed structs, each
// primitive with its targets and HDMC streams, and the target accessors written back.

#include "gltf_doc.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <map>
#include <memory>
#include <numeric>
#include <set>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "draco_io.h"
#include "gltf_validate.h"

namespace hdmc::gltf::detail {

// ------------------------------------------------------------------------------------------------
// Extension objects (typed, checked)

// gltf_validate checked every member's type and index (hdmc_extension there).
HdmcExt parse_hdmc_ext(const tinygltf::Value& v) {
    HdmcExt e;
    e.buffer_view = int(v.Get("bufferView").GetNumberAsDouble());
    if (v.Has("base")) e.base = v.Get("base").Get<bool>();
    if (v.Has("delta")) e.delta = v.Get("delta").Get<bool>();
    if (v.Has("attributes")) {
        const tinygltf::Value& a = v.Get("attributes");
        for (const std::string& k : a.Keys())
            e.attributes[k] = int(a.Get(k).GetNumberAsDouble());
    }
    return e;
}

DracoExt parse_draco_ext(const Doc& d, const tinygltf::Value& v, const std::string& where) {
    std::string w = where + ".extensions." + kDracoExtension;
    DracoExt e;
    if (!v.IsObject()) d.fail(w + ": not an object");
    if (!v.Has("bufferView") || !v.Get("bufferView").IsNumber())
        d.fail(w + ".bufferView: missing or not a number");
    double bv = v.Get("bufferView").GetNumberAsDouble();
    if (bv != std::floor(bv) || bv < 0 || bv >= double(d.model.bufferViews.size()))
        d.fail(w + ".bufferView: " + std::to_string(bv) + " out of range");
    e.buffer_view = int(bv);
    if (!v.Has("attributes") || !v.Get("attributes").IsObject())
        d.fail(w + ".attributes: missing or not an object");
    const tinygltf::Value& attrs = v.Get("attributes");
    for (const std::string& k : attrs.Keys()) {
        if (!attrs.Get(k).IsNumber()) d.fail(w + ".attributes." + k + ": not a number");
        e.attributes[k] = int(attrs.Get(k).GetNumberAsDouble());
    }
    return e;
}

// ------------------------------------------------------------------------------------------------
// Morph primitives

bool has_position_target(const tinygltf::Primitive& p) {
    for (const auto& t : p.targets)
        if (t.count("POSITION")) return true;
    return false;
}

// A primitive whose stream supplies its base: POSITION is the decoded frame 0 and the indices the
// stream's connectivity, in the stream's triangle order; their accessors only give the counts.
void read_stream_base(const Doc& d, Prim& r, const tinygltf::Primitive& pr) {
    std::string w = r.where + ".extensions." + kExtensionName;
    if (r.draco) d.fail(w + ".base: the primitive's base is already Draco-coded");
    if (pr.indices < 0) d.fail(w + ".base: the primitive has no indices accessor to supply");
    size_t length = 0;
    const uint8_t* bytes = view_bytes(d, r.hdmc_ext.buffer_view, w, &length);
    hdmc_stream_info info;
    std::vector<uint32_t> triangles;
    check_stream(d, r, bytes, length, info, "", &triangles);
    size_t index_count = accessor_at(d, pr.indices, r.where + ".indices").count;
    if (triangles.size() != index_count || index_count == 0)
        d.fail(w + ".base: the stream carries " + std::to_string(info.triangle_count) +
               " triangles, the indices accessor counts " + std::to_string(index_count) +
               " indices");
    r.indices = std::move(triangles);
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    o.max_memory = d.limits.max_memory;
    hdmc_decoder* dec = nullptr;
    hdmc_result res = hdmc_decoder_create_with_options(&dec, bytes, length, &o);
    if (res == HDMC_OK) {
        r.base.assign(r.V * 3, 0.0f);
        res = hdmc_decoder_decode_frame(dec, 0, r.base.data(), r.base.size());
        hdmc_decoder_destroy(dec);
    }
    if (res != HDMC_OK) d.fail(w + ": " + hdmc_result_message(res));
}

// Reads the base and the layout of one primitive with targets (not the target data).
Prim read_prim(const Doc& d, size_t m, size_t p) {
    const tinygltf::Primitive& pr = d.model.meshes[m].primitives[p];
    Prim r;
    r.mesh = m;
    r.prim = p;
    r.where = prim_name(m, p);
    r.T = pr.targets.size();
    if (pr.mode != -1 && pr.mode != kModeTriangles)
        d.fail(r.where + ": mode " + std::to_string(pr.mode) +
               " with morph targets: only triangle lists (mode 4) can be compressed");
    auto pos = pr.attributes.find("POSITION");
    if (pos == pr.attributes.end())
        d.fail(r.where + ": has morph targets but no POSITION attribute");
    const tinygltf::Accessor& pa = accessor_at(d, pos->second, r.where + ".attributes.POSITION");
    r.V = pa.count;
    if (r.V == 0 || r.V > HDMC_MAX_VERTICES)
        d.fail(r.where + ".attributes.POSITION: " + std::to_string(r.V) +
               " vertices (1 .. 2^24 supported)");

    auto ext = pr.extensions.find(kDracoExtension);
    if (ext != pr.extensions.end()) {
        r.draco = true;
        r.draco_ext = parse_draco_ext(d, ext->second, r.where);
        size_t length = 0;
        const uint8_t* bytes = view_bytes(d, r.draco_ext.buffer_view,
                                          r.where + ".extensions." + kDracoExtension, &length);
        detail::DracoMesh dm;
        std::string error;
        if (!detail::draco_decode(bytes, length, dm, error))
            d.fail(r.where + ".extensions." + kDracoExtension + ": " + error);
        if (dm.point_count != r.V)
            d.fail(r.where + ": the Draco mesh has " + std::to_string(dm.point_count) +
                   " points, POSITION accessor says " + std::to_string(r.V));
        auto id = r.draco_ext.attributes.find("POSITION");
        if (id == r.draco_ext.attributes.end() || !dm.attributes.count(id->second) ||
            dm.components[id->second] != 3)
            d.fail(r.where + ".extensions." + kDracoExtension +
                   ": no 3-component POSITION attribute");
        r.base = dm.attributes[id->second];
        r.indices = dm.indices;
        for (const char* name : kStreamAttributes) {
            auto at = r.draco_ext.attributes.find(name);
            if (at == r.draco_ext.attributes.end() || !dm.attributes.count(at->second)) continue;
            int n = dm.components[at->second];
            if (n < 3)
                d.fail(r.where + ": the Draco " + name + " attribute has " + std::to_string(n) +
                       " components");
            r.base_attributes[name] = xyz_of(dm.attributes[at->second].data(), r.V, size_t(n));
        }
    } else {
        if (pa.type != TINYGLTF_TYPE_VEC3) d.fail(r.where + ".attributes.POSITION: not VEC3");
        r.base = to_float(
            read_accessor(d, pos->second, r.where + ".attributes.POSITION", TINYGLTF_TYPE_VEC3));
        for (const char* name : kStreamAttributes) {
            auto at = pr.attributes.find(name);
            if (at == pr.attributes.end()) continue;
            std::string aw = r.where + ".attributes." + name;
            int n = type_components(accessor_at(d, at->second, aw).type);
            if (n < 3) d.fail(aw + ": not VEC3 or VEC4");
            r.base_attributes[name] =
                xyz_of(read_accessor(d, at->second, aw, -1).data(), r.V, size_t(n));
        }
        if (pr.indices >= 0) {
            const tinygltf::Accessor& ia = accessor_at(d, pr.indices, r.where + ".indices");
            if (ia.type != TINYGLTF_TYPE_SCALAR ||
                (ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                 ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                 ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
                d.fail(r.where + ".indices: not a SCALAR of unsigned integers");
            std::vector<double> idx =
                read_accessor(d, pr.indices, r.where + ".indices", TINYGLTF_TYPE_SCALAR);
            r.indices.resize(idx.size());
            for (size_t i = 0; i < idx.size(); ++i) {
                if (idx[i] >= double(r.V))
                    d.fail(r.where + ".indices: index " + std::to_string(size_t(idx[i])) + " at " +
                           std::to_string(i) + " >= vertex count " + std::to_string(r.V));
                r.indices[i] = uint32_t(idx[i]);
            }
        } else {
            r.indices.resize(r.V);
            std::iota(r.indices.begin(), r.indices.end(), 0u);
        }
    }
    if (r.indices.size() % 3)
        d.fail(r.where + ": " + std::to_string(r.indices.size()) +
               " indices is not a whole number of triangles");

    for (size_t t = 0; t < r.T; ++t) {
        auto tp = pr.targets[t].find("POSITION");
        int acc = tp == pr.targets[t].end() ? -1 : tp->second;
        std::string tw = r.where + ".targets[" + std::to_string(t) + "].POSITION";
        if (acc >= 0) {
            const tinygltf::Accessor& ta = accessor_at(d, acc, tw);
            if (ta.type != TINYGLTF_TYPE_VEC3)
                d.fail(tw + ": accessor " + std::to_string(acc) + " is not VEC3");
            if (ta.count != r.V)
                d.fail(tw + ": accessor " + std::to_string(acc) + " has " +
                       std::to_string(ta.count) + " vertices, the base has " + std::to_string(r.V));
        }
        for (const auto& kv : pr.targets[t]) {
            const tinygltf::Accessor& ta = accessor_at(
                d, kv.second, r.where + ".targets[" + std::to_string(t) + "]." + kv.first);
            // glTF 2.0 3.7.2.2: NORMAL and TANGENT displacements are VEC3 too (a stream would
            // otherwise write three components into fewer on decode).
            if ((kv.first == "NORMAL" || kv.first == "TANGENT") && ta.type != TINYGLTF_TYPE_VEC3)
                d.fail(r.where + ".targets[" + std::to_string(t) + "]." + kv.first +
                       ": accessor " + std::to_string(kv.second) + " is not VEC3");
            if (ta.count != r.V)
                d.fail(r.where + ".targets[" + std::to_string(t) + "]." + kv.first + ": accessor " +
                       std::to_string(kv.second) + " has " + std::to_string(ta.count) +
                       " vertices, the base has " + std::to_string(r.V));
        }
        r.target_position.push_back(acc);
    }
    auto h = pr.extensions.find(kExtensionName);
    if (h != pr.extensions.end()) {
        r.hdmc = true;
        r.hdmc_ext = parse_hdmc_ext(h->second);
        if (r.hdmc_ext.base) read_stream_base(d, r, pr);
    }
    return r;
}

// Absolute frames: frame 0 = base, frame t + 1 = base + target t (read from the accessors).
std::vector<float> read_frames(const Doc& d, const Prim& r) {
    check_budget(d, double(r.T + 1) * double(r.V) * 3 * sizeof(float), r.where + ": its frames");
    std::vector<float> frames((r.T + 1) * r.V * 3);
    std::copy(r.base.begin(), r.base.end(), frames.begin());
    for (size_t t = 0; t < r.T; ++t) {
        float* f = &frames[(t + 1) * r.V * 3];
        std::copy(r.base.begin(), r.base.end(), f);
        if (r.target_position[t] < 0) continue;
        std::vector<double> delta = read_accessor(
            d, r.target_position[t], r.where + ".targets[" + std::to_string(t) + "].POSITION",
            TINYGLTF_TYPE_VEC3);
        for (size_t i = 0; i < delta.size(); ++i)
            f[i] = float(double(f[i]) + delta[i]);
    }
    return frames;
}

std::vector<Prim> morph_prims(const Doc& d) {
    std::vector<Prim> out;
    for (size_t m = 0; m < d.model.meshes.size(); ++m)
        for (size_t p = 0; p < d.model.meshes[m].primitives.size(); ++p) {
            const tinygltf::Primitive& pr = d.model.meshes[m].primitives[p];
            if (pr.targets.empty() && !pr.extensions.count(kExtensionName)) continue;
            // Points, lines and primitives without positions keep their targets as they are:
            // the file stays valid, only those targets stay uncompressed.
            bool codable =
                (pr.mode == -1 || pr.mode == kModeTriangles) && pr.attributes.count("POSITION");
            if (!codable && !pr.extensions.count(kExtensionName)) continue;
            out.push_back(read_prim(d, m, p));
        }
    return out;
}

void check_stream(const Doc& d, const Prim& r, const uint8_t* bytes, size_t length,
                  hdmc_stream_info& info, const std::string& where,
                  std::vector<uint32_t>* triangles) {
    std::string w = where.empty() ? r.where + ".extensions." + kExtensionName : where;
    hdmc_result res = hdmc_read_info(&info, bytes, length);
    if (res != HDMC_OK) d.fail(w + ": " + hdmc_result_message(res));
    if (info.vertex_count != r.V || info.frame_count != r.T + 1)
        d.fail(w + ": the stream has " + std::to_string(info.frame_count) + " frames of " +
               std::to_string(info.vertex_count) + " vertices, the primitive needs " +
               std::to_string(r.T + 1) + " (base + " + std::to_string(r.T) + " targets) of " +
               std::to_string(r.V));
    // The connectivity block is decoded even where nothing uses it (a paper-mode stream's frames
    // never read it, and glTF takes the triangles from the primitive): a block that does not
    // decode makes the stream corrupt (docs/FORMAT.md 3), as `hdmc decode` of an .hdmc finds.
    // hdmc_decode_connectivity's traversal state grows with V and T, as a best-mode decoder's.
    hdmc_stream_info as_best = info;
    as_best.mode = HDMC_MODE_BEST;
    if (d.limits.max_memory && hdmc_decoder_memory(&as_best) > d.limits.max_memory)
        d.fail(w + ": decoding " + std::to_string(info.vertex_count) + " vertices and " +
               std::to_string(info.triangle_count) + " triangles is over the memory budget");
    // Into untouched memory first: a block that claims more than it codes fails at its first
    // impossible index, before the claim costs anything (the CLI's decode does the same).
    const size_t index_count = size_t(info.triangle_count) * 3;
    std::unique_ptr<uint32_t[]> decoded(new uint32_t[index_count ? index_count : 1]);
    res = hdmc_decode_connectivity(decoded.get(), index_count, bytes, length);
    if (res != HDMC_OK) d.fail(w + ": " + hdmc_result_message(res));
    if (triangles) triangles->assign(decoded.get(), decoded.get() + index_count);
}

// The stream of an EXT_hdmc_morph_compression primitive: checked against the primitive's counts,
// and decoded into target deltas. Returns the stream's bytes.
std::pair<const uint8_t*, size_t> prim_stream(const Doc& d, const Prim& r, hdmc_stream_info& info,
                                              std::vector<float>& deltas) {
    std::string w = r.where + ".extensions." + kExtensionName;
    size_t length = 0;
    const uint8_t* bytes = view_bytes(d, r.hdmc_ext.buffer_view, w, &length);
    info = decode_stream_deltas(d, r, bytes, length, r.hdmc_ext.delta ? nullptr : r.base.data(), w,
                                deltas);
    return {bytes, length};
}

hdmc_stream_info decode_stream_deltas(const Doc& d, const Prim& r, const uint8_t* bytes,
                                      size_t length, const float* base, const std::string& where,
                                      std::vector<float>& deltas) {
    hdmc_stream_info info;
    check_stream(d, r, bytes, length, info, where);
    check_budget(d,
                 double(r.T) * double(r.V) * 3 * sizeof(float) +
                     double(hdmc_decoder_memory(&info)),
                 where + ": decoding " + std::to_string(r.T) + " targets of " +
                     std::to_string(r.V) + " vertices");
    try {
        decode_morph_stream(deltas, bytes, length, base, r.V, r.T, where);
    } catch (const Error& e) {
        d.fail(e.what());
    }
    return info;
}

void decode_prim_stream(const Doc& d, const Prim& r, std::vector<float>& deltas) {
    hdmc_stream_info info;
    prim_stream(d, r, info, deltas);
}

void add_unique(std::vector<std::string>& list, const std::string& s) {
    if (std::find(list.begin(), list.end(), s) == list.end()) list.push_back(s);
}
void remove_all(std::vector<std::string>& list, const std::string& s) {
    list.erase(std::remove(list.begin(), list.end(), s), list.end());
}

// How many places refer to each accessor (so a shared target accessor is copied, not cleared).
// Writes deltas (V * 3 floats) into target accessor `acc` of the primitive, as plain data or
// (plain == false) as an accessor without bufferView whose min/max describe the decoded data.
int replace_accessor(Doc& d, std::vector<int>& uses, int index, tinygltf::Accessor a) {
    tinygltf::Model& m = d.model;
    if (index >= 0 && uses[size_t(index)] == 1) {
        m.accessors[size_t(index)] = std::move(a);
        return index;
    }
    if (index >= 0) --uses[size_t(index)];
    m.accessors.push_back(std::move(a));
    uses.push_back(1);
    return int(m.accessors.size() - 1);
}

void store_target(Doc& d, Prim& r, size_t t, const float* delta, bool plain,
                  std::vector<int>& uses) {
    store_target_attribute(d, r, t, "POSITION", delta, plain, uses);
}

void store_target_attribute(Doc& d, Prim& r, size_t t, const std::string& attribute,
                            const float* delta, bool plain, std::vector<int>& uses) {
    tinygltf::Model& m = d.model;
    int& slot = m.meshes[r.mesh].primitives[r.prim].targets[t][attribute];
    int acc = slot;
    if (uses[size_t(acc)] > 1) { // shared with something else: give this target its own copy
        m.accessors.push_back(m.accessors[size_t(acc)]);
        --uses[size_t(acc)];
        acc = int(m.accessors.size() - 1);
        uses.push_back(1);
        slot = acc;
        if (attribute == "POSITION") r.target_position[t] = acc;
    }
    tinygltf::Accessor& a = m.accessors[size_t(acc)];
    std::vector<float> values(delta, delta + r.V * 3);
    std::vector<double> stored;
    std::vector<uint8_t> bytes = pack_components(values, a.componentType, a.normalized, stored);
    set_min_max(a, stored, 3);
    a.count = r.V; // --draco-base: the decoded point count
    a.sparse = decltype(a.sparse)();
    a.sparse.isSparse = false;
    a.byteOffset = 0;
    a.bufferView = -1;
    if (!plain) {
        // The decoder supplies these values, so min/max only need to bound them (players use
        // them for bounds, which stay within 10 % per component): 2 digits instead of 17 per
        // number keep the JSON of a mesh cache, one accessor per frame, small.
        if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
            for (size_t c = 0; c < a.minValues.size(); ++c) {
                a.minValues[c] = round_outward(a.minValues[c], false);
                a.maxValues[c] = round_outward(a.maxValues[c], true);
            }
        return;
    }
    // Vertex attributes need 4-byte aligned elements: 8- and 16-bit VEC3 targets get padding.
    size_t elem = component_size(a.componentType) * 3, stride = (elem + 3) & ~size_t(3);
    if (stride != elem) {
        std::vector<uint8_t> padded(r.V * stride, 0);
        for (size_t i = 0; i < r.V; ++i)
            std::memcpy(&padded[i * stride], &bytes[i * elem], elem);
        bytes.swap(padded);
    }
    a.bufferView = add_pending_view(d, std::move(bytes), TINYGLTF_TARGET_ARRAY_BUFFER);
    if (stride != elem) m.bufferViews[size_t(a.bufferView)].byteStride = int(stride);
}

} // namespace hdmc::gltf::detail
