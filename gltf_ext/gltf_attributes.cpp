// NORMAL and TANGENT morph targets as HDMC streams of their own.
//
// A smooth-shaded mesh cache carries one NORMAL delta per vertex and frame, as many bytes as its
// POSITION targets. Those normals move with the surface: they are as coherent in time (temporal
// prediction) and along the mesh (neighbour prediction) as the positions, so the same codec
// codes them, with a step in the units of a unit normal. Frame 0 of such a stream is the base
// attribute the file carries; frame t + 1 is the input's attribute in target t's pose.

#include <cmath>
#include <cstring>

#include "gltf_doc.h"

namespace hdmc::gltf {

double degrees_between(const float* a, const float* b) {
    double dot = 0, cx = a[1] * double(b[2]) - a[2] * double(b[1]),
           cy = a[2] * double(b[0]) - a[0] * double(b[2]),
           cz = a[0] * double(b[1]) - a[1] * double(b[0]);
    for (int c = 0; c < 3; ++c)
        dot += double(a[c]) * b[c];
    double cross = std::sqrt(cx * cx + cy * cy + cz * cz);
    if (cross == 0 && dot == 0) return -1;
    return std::atan2(cross, dot) * (180 / M_PI);
}

} // namespace hdmc::gltf

namespace hdmc::gltf::detail {

namespace {

void drop_targets(Doc& d, Prim& r, const char* name, std::vector<int>& uses,
                  PrimitiveReport::Attribute& report) {
    tinygltf::Primitive& pr = d.model.meshes[r.mesh].primitives[r.prim];
    for (size_t t = 0; t < pr.targets.size(); ++t) {
        auto& target = pr.targets[t];
        auto it = target.find(name);
        if (it == target.end()) continue;
        // glTF requires an attribute in every target, and the weights still index this one.
        if (target.size() == 1)
            d.fail(
                r.where + ".targets[" + std::to_string(t) + "]: has only " + name +
                ", so dropping it would leave the target empty (use --normals keep or compress)");
        report.raw_bytes += r.V * 12;
        int acc = it->second;
        if (uses[size_t(acc)] == 1) { // nothing else reads it: its data goes with the target
            tinygltf::Accessor& a = d.model.accessors[size_t(acc)];
            a.bufferView = -1;
            a.byteOffset = 0;
            a.sparse = decltype(a.sparse)();
            a.minValues.clear();
            a.maxValues.clear();
        }
        --uses[size_t(acc)];
        target.erase(it);
    }
    report.dropped = true;
}

} // namespace

void code_target_attributes(Doc& d, Prim& r, const EncodeOptions& o, hdmc_structure structure,
                            const std::map<std::string, std::vector<float>>& input_base,
                            const std::vector<uint32_t>& order, std::vector<int>& uses,
                            PrimitiveReport& report, tinygltf::Value::Object& ext) {
    if (o.normals == TargetAttributes::keep) return;
    tinygltf::Value::Object streams;
    for (const char* name : kStreamAttributes) {
        const tinygltf::Primitive& pr = d.model.meshes[r.mesh].primitives[r.prim];
        std::vector<int> acc(r.T, -1);
        bool any = false;
        for (size_t t = 0; t < r.T; ++t) {
            auto it = pr.targets[t].find(name);
            if (it != pr.targets[t].end()) acc[t] = it->second, any = true;
        }
        if (!any) continue;
        PrimitiveReport::Attribute ar;
        ar.name = name;
        if (o.normals == TargetAttributes::drop) {
            drop_targets(d, r, name, uses, ar);
            report.attributes.push_back(ar);
            continue;
        }
        auto base_it = r.base_attributes.find(name);
        auto input_it = input_base.find(name);
        if (base_it == r.base_attributes.end() || input_it == input_base.end())
            d.fail(r.where + ": " + name + " morph targets but no " + name + " attribute");
        const std::vector<float>& base = base_it->second;   // the file's (Draco-decoded) base
        const std::vector<float>& input = input_it->second; // the input's, in input order
        size_t n = r.V * 3;
        hdmc_encode_options c = o.codec;
        c.step = o.normal_step;
        c.structure = structure;
        c.progress = nullptr;
        size_t triangles = c.mode == HDMC_MODE_BEST ? r.indices.size() / 3 : 0;
        check_budget(d, encode_bytes(r.V, r.T + 1, triangles, c, 1, false),
                     r.where + ": coding " + name + " targets");
        std::vector<float> frames((r.T + 1) * n);
        std::copy(base.begin(), base.end(), frames.begin());
        for (size_t t = 0; t < r.T; ++t) {
            float* f = &frames[(t + 1) * n];
            if (acc[t] < 0) { // shown as the base: code it so
                std::copy(base.begin(), base.end(), f);
                continue;
            }
            std::vector<double> delta =
                read_accessor(d, acc[t], r.where + ".targets[" + std::to_string(t) + "]." + name,
                              TINYGLTF_TYPE_VEC3);
            for (size_t p = 0; p < r.V; ++p) {
                size_t src = order.empty() ? p : order[p];
                for (size_t c = 0; c < 3; ++c)
                    f[p * 3 + c] = float(double(input[src * 3 + c]) + delta[p * 3 + c]);
            }
        }
        std::vector<float> recon;
        std::vector<uint8_t> stream = encode_stream(d, frames, r.V, r.T + 1, r.indices, triangles,
                                                    c, recon, r.where + ": " + name + " targets");
        ar.stream_bytes = stream.size();
        ar.step = c.step;
        double sum = 0;
        size_t count = 0;
        std::vector<float> delta(n);
        for (size_t t = 0; t < r.T; ++t) {
            if (acc[t] < 0) continue;
            const float* rec = &recon[(t + 1) * n];
            for (size_t k = 0; k < n; ++k)
                delta[k] = rec[k] - base[k];
            store_target_attribute(d, r, t, name, delta.data(), o.fallback, uses);
            ar.raw_bytes += r.V * 12;
            for (size_t p = 0; p < r.V; ++p) {
                float shown[3];
                for (size_t k = 0; k < 3; ++k)
                    shown[k] = base[p * 3 + k] + delta[p * 3 + k];
                double deg = degrees_between(shown, &frames[(t + 1) * n + p * 3]);
                if (deg < 0) continue;
                sum += deg;
                ++count;
                ar.max_degrees = std::max(ar.max_degrees, deg);
            }
        }
        ar.mean_degrees = count ? sum / double(count) : 0;
        streams[name] = tinygltf::Value(add_pending_view(d, std::move(stream), 0));
        report.attributes.push_back(ar);
    }
    if (!streams.empty()) ext["attributes"] = tinygltf::Value(streams);
}

void decode_target_attributes(Doc& d, Prim& r, std::vector<int>* uses,
                              std::vector<PrimitiveReport::Attribute>* reports) {
    for (const auto& kv : r.hdmc_ext.attributes) {
        std::string w = r.where + ".extensions." + kExtensionName + ".attributes." + kv.first;
        auto base = r.base_attributes.find(kv.first);
        if (base == r.base_attributes.end())
            d.fail(w + ": the primitive has no " + kv.first + " attribute");
        size_t length = 0;
        const uint8_t* bytes = view_bytes(d, kv.second, w, &length);
        std::vector<float> deltas;
        hdmc_stream_info info =
            decode_stream_deltas(d, r, bytes, length, base->second.data(), w, deltas);
        if (reports) {
            PrimitiveReport::Attribute ar;
            ar.name = kv.first;
            ar.stream_bytes = length;
            ar.step = info.step;
            reports->push_back(ar);
        }
        const tinygltf::Primitive& pr = d.model.meshes[r.mesh].primitives[r.prim];
        for (size_t t = 0; t < r.T; ++t)
            if (pr.targets[t].count(kv.first)) {
                if (uses)
                    store_target_attribute(d, r, t, kv.first, &deltas[t * r.V * 3], true, *uses);
                if (reports) reports->back().raw_bytes += r.V * 12;
            }
    }
}

} // namespace hdmc::gltf::detail
