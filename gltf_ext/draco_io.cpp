// libdraco glue: decoding KHR_draco_mesh_compression streams and encoding base meshes.
//
// Draco's Edgebreaker coder reorders vertices, and the glTF extension requires morph targets
// (which Draco does not code) to follow the decoded order. Draco reports no such mapping, so
// we learn it: a second encoding carries each vertex's index as an extra integer attribute.
// The attribute is per vertex, so it adds no attribute seams and cannot change the traversal;
// we still check that both encodings decode to the same positions before trusting it.

#include "draco_io.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <memory>
#include <sstream>

#include <draco/compression/decode.h>
#include <draco/compression/expert_encode.h>
#include <draco/mesh/mesh.h>

namespace hdmc::gltf::detail {

namespace {

draco::GeometryAttribute::Type semantic_type(const std::string& name) {
    if (name == "POSITION") return draco::GeometryAttribute::POSITION;
    if (name == "NORMAL") return draco::GeometryAttribute::NORMAL;
    if (name.compare(0, 9, "TEXCOORD_") == 0) return draco::GeometryAttribute::TEX_COORD;
    if (name.compare(0, 6, "COLOR_") == 0) return draco::GeometryAttribute::COLOR;
    return draco::GeometryAttribute::GENERIC;
}

bool read_mesh(const draco::Mesh& m, DracoMesh& out, std::string& error) {
    out.point_count = m.num_points();
    out.indices.resize(size_t(m.num_faces()) * 3);
    for (draco::FaceIndex f(0); f < m.num_faces(); ++f)
        for (int c = 0; c < 3; ++c) {
            uint32_t p = m.face(f)[c].value();
            if (p >= out.point_count) {
                error = "face refers to a point out of range";
                return false;
            }
            out.indices[size_t(f.value()) * 3 + size_t(c)] = p;
        }
    for (int a = 0; a < m.num_attributes(); ++a) {
        const draco::PointAttribute* att = m.attribute(a);
        int n = att->num_components();
        if (n < 1 || n > 16) {
            error = "attribute with " + std::to_string(n) + " components";
            return false;
        }
        std::vector<float>& v = out.attributes[int(att->unique_id())];
        v.assign(out.point_count * size_t(n), 0.0f);
        out.components[int(att->unique_id())] = n;
        for (draco::PointIndex p(0); p < m.num_points(); ++p) {
            draco::AttributeValueIndex avi = att->mapped_index(p);
            if (avi.value() >= att->size()) {
                error = "attribute value out of range";
                return false;
            }
            if (!att->ConvertValue<float>(avi, int8_t(n), &v[size_t(p.value()) * size_t(n)])) {
                error = "attribute cannot be read as numbers";
                return false;
            }
        }
    }
    return true;
}

std::string number(double v) {
    std::ostringstream s;
    s.precision(3);
    s << v;
    return s.str();
}

// libdraco checks little of what it is given, and what it misses ends in a crash or in silently
// wrong data (libdraco 1.5, read in its sources): a quantised float attribute's range
// (max - min, in float) that overflows to infinity sends NaN through the quantiser, whose
// integer cast yields INT_MIN, and the entropy coder indexes a histogram with it (SIGSEGV in
// ComputeShannonEntropy); a step range / (2^bits - 1) below the smallest normal float makes
// the inverse step infinite and every value decodes to garbage; a range near FLT_MAX
// dequantises to infinity (q * step overflows before the minimum is added); no vertices reads
// past an empty buffer; an index past the vertices reads past the attribute. Each is refused
// here, before Draco sees the mesh. The bounds mirror Draco's float arithmetic with a margin
// of 2^-20 (its rounding errs by a few 2^-24). Octahedral normals take any finite vector.
bool check_encodable(const std::vector<DracoAttribute>& attributes, size_t vertex_count,
                     const uint32_t* indices, size_t triangle_count, size_t max_memory,
                     std::string& error) {
    // The vertex-order probe carries each index through a float (read_mesh), exact to 2^24.
    constexpr size_t kMaxVertices = size_t(1) << 24;
    if (vertex_count == 0) {
        error = "no vertices";
        return false;
    }
    if (vertex_count > kMaxVertices) {
        error = std::to_string(vertex_count) + " vertices, more than the " +
                std::to_string(kMaxVertices) + " a Draco base supports here";
        return false;
    }
    if (max_memory && vertex_count * 8 > max_memory) {
        error = std::to_string(vertex_count) + " vertices: Draco would need more than the " +
                std::to_string(max_memory >> 20) + " MB memory budget";
        return false;
    }
    size_t proper = 0;
    for (size_t t = 0; t < triangle_count; ++t) {
        const uint32_t* f = indices + t * 3;
        for (int c = 0; c < 3; ++c)
            if (f[c] >= vertex_count) {
                error = "triangle " + std::to_string(t) + " refers to vertex " +
                        std::to_string(f[c]) + " of " + std::to_string(vertex_count);
                return false;
            }
        if (f[0] != f[1] && f[1] != f[2] && f[2] != f[0]) ++proper;
    }
    // Edgebreaker refuses such a mesh and the sequential coder writes one its decoder refuses.
    if (proper == 0) {
        error = "no triangle with three distinct vertices";
        return false;
    }
    for (const DracoAttribute& a : attributes) {
        const std::string& w = a.name;
        if (a.components < 1 || a.components > 16 || a.bits < 0 || a.bits > 30 ||
            a.values.size() != vertex_count * size_t(a.components)) {
            error = w + ": " + std::to_string(a.components) + " components, " +
                    std::to_string(a.values.size()) + " values, " + std::to_string(a.bits) +
                    " bits do not make a Draco attribute";
            return false;
        }
        for (float v : a.values)
            if (a.integer ? !(v >= 0 && v <= 65535 && v == std::floor(v)) : !std::isfinite(v)) {
                error = w + ": value " + number(v) + " is not " +
                        (a.integer ? "a 16-bit unsigned integer" : "finite");
                return false;
            }
        // Draco's entropy coder sizes a histogram by the largest symbol, int per value up to it:
        // a b-bit quantised attribute's residuals reach 2^b (measured: 3.3 GB at 30 bits on an
        // 8-vertex mesh), the order probe's vertex indices 2 V.
        if (max_memory && a.bits > 0 && (size_t(4) << a.bits) > max_memory) {
            error = w + ": Draco's " + std::to_string(a.bits) + "-bit quantisation needs " +
                    std::to_string((size_t(4) << a.bits) >> 20) + " MB, more than the " +
                    std::to_string(max_memory >> 20) + " MB memory budget";
            return false;
        }
        if (a.integer || a.bits == 0 || semantic_type(a.name) == draco::GeometryAttribute::NORMAL)
            continue;
        size_t n = size_t(a.components);
        std::vector<float> lo(a.values.begin(), a.values.begin() + long(n)), hi = lo;
        for (size_t i = n; i < a.values.size(); ++i) {
            lo[i % n] = std::min(lo[i % n], a.values[i]);
            hi[i % n] = std::max(hi[i % n], a.values[i]);
        }
        float range = 0;
        for (size_t c = 0; c < n; ++c)
            range = std::max(range, hi[c] - lo[c]); // in float, as Draco computes it
        if (range == 0) continue;                   // Draco then quantises with range 1
        const double margin = 1 + 0x1p-20;
        double step = double(range) / double((1u << a.bits) - 1);
        bool fits = std::isfinite(range) && double(range) * margin <= FLT_MAX && step >= FLT_MIN;
        for (size_t c = 0; c < n && fits; ++c)
            fits = std::max(std::fabs(double(lo[c])), std::fabs(double(hi[c])) + step) * margin <=
                   FLT_MAX;
        if (!fits) {
            double wide = 0;
            for (size_t c = 0; c < n; ++c)
                wide = std::max(wide, double(hi[c]) - double(lo[c]));
            error = w + ": a range of " + number(wide) + " that Draco's " + std::to_string(a.bits) +
                    "-bit quantisation cannot code";
            return false;
        }
    }
    return true;
}

bool encode_once(const std::vector<DracoAttribute>& attributes, size_t vertex_count,
                 const uint32_t* indices, size_t triangle_count, bool edgebreaker, int speed,
                 bool with_index, std::vector<uint8_t>& bytes, std::map<std::string, int>& ids,
                 std::string& error) {
    draco::Mesh mesh;
    mesh.set_num_points(uint32_t(vertex_count));
    for (size_t t = 0; t < triangle_count; ++t)
        mesh.AddFace({draco::PointIndex(indices[t * 3]), draco::PointIndex(indices[t * 3 + 1]),
                      draco::PointIndex(indices[t * 3 + 2])});
    // Quantisation per attribute, not per semantic (draco::Encoder), so that what Draco
    // quantises is what check_encodable checked.
    std::vector<std::pair<int, int>> bits;
    for (const DracoAttribute& a : attributes) {
        draco::GeometryAttribute ga;
        ga.Init(semantic_type(a.name), nullptr, uint8_t(a.components),
                a.integer ? draco::DT_UINT16 : draco::DT_FLOAT32, false,
                int64_t(a.components) * (a.integer ? 2 : 4), 0);
        int id = mesh.AddAttribute(ga, true, uint32_t(vertex_count));
        draco::PointAttribute* pa = mesh.attribute(id);
        std::vector<uint16_t> u(size_t(a.components));
        for (size_t v = 0; v < vertex_count; ++v) {
            const float* src = &a.values[v * size_t(a.components)];
            if (a.integer) {
                for (int c = 0; c < a.components; ++c)
                    u[size_t(c)] = uint16_t(src[c]);
                pa->SetAttributeValue(draco::AttributeValueIndex(uint32_t(v)), u.data());
            } else {
                pa->SetAttributeValue(draco::AttributeValueIndex(uint32_t(v)), src);
            }
        }
        ids[a.name] = int(pa->unique_id());
        if (a.bits > 0) bits.emplace_back(id, a.bits);
    }
    if (with_index) {
        draco::GeometryAttribute ga;
        ga.Init(draco::GeometryAttribute::GENERIC, nullptr, 1, draco::DT_UINT32, false, 4, 0);
        int id = mesh.AddAttribute(ga, true, uint32_t(vertex_count));
        draco::PointAttribute* pa = mesh.attribute(id);
        for (uint32_t v = 0; v < vertex_count; ++v)
            pa->SetAttributeValue(draco::AttributeValueIndex(v), &v);
    }
    draco::ExpertEncoder encoder(mesh);
    for (const auto& b : bits)
        encoder.SetAttributeQuantization(b.first, b.second);
    encoder.SetSpeedOptions(speed, speed);
    encoder.SetEncodingMethod(edgebreaker ? draco::MESH_EDGEBREAKER_ENCODING
                                          : draco::MESH_SEQUENTIAL_ENCODING);
    draco::EncoderBuffer buffer;
    draco::Status st = encoder.EncodeToBuffer(&buffer);
    if (!st.ok()) {
        error = std::string("Draco encoder: ") + st.error_msg();
        return false;
    }
    bytes.assign(buffer.data(), buffer.data() + buffer.size());
    return true;
}

// A backstop for check_encodable's bounds: infinity must not reach a file as base data.
bool decoded_finite(const DracoMesh& m, std::string& error) {
    for (const auto& kv : m.attributes)
        for (float v : kv.second)
            if (!std::isfinite(v)) {
                error = "Draco decoded a non-finite value";
                return false;
            }
    return true;
}

} // namespace

bool draco_decode(const uint8_t* data, size_t size, DracoMesh& mesh, std::string& error) {
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(data), size);
    draco::Decoder decoder;
    auto result = decoder.DecodeMeshFromBuffer(&buffer);
    if (!result.ok()) {
        error = std::string("Draco decoder: ") + result.status().error_msg();
        return false;
    }
    return read_mesh(*result.value(), mesh, error);
}

bool draco_encode(const std::vector<DracoAttribute>& attributes, size_t vertex_count,
                  const uint32_t* indices, size_t triangle_count, bool edgebreaker, int speed,
                  bool want_order, bool strict_order, size_t max_memory, DracoEncoded& out,
                  std::string& error) {
    out = DracoEncoded();
    if (!check_encodable(attributes, vertex_count, indices, triangle_count, max_memory, error) ||
        !encode_once(attributes, vertex_count, indices, triangle_count, edgebreaker, speed, false,
                     out.bytes, out.ids, error) ||
        !draco_decode(out.bytes.data(), out.bytes.size(), out.decoded, error) ||
        !decoded_finite(out.decoded, error))
        return false;
    if (!want_order) return true;

    std::vector<uint8_t> probe;
    std::map<std::string, int> probe_ids;
    DracoMesh probed;
    if (!encode_once(attributes, vertex_count, indices, triangle_count, edgebreaker, speed, true,
                     probe, probe_ids, error) ||
        !draco_decode(probe.data(), probe.size(), probed, error))
        return false;
    int index_id = -1;
    for (const auto& kv : probed.components)
        if (!out.decoded.attributes.count(kv.first)) index_id = kv.first;
    int pos_id = out.ids.count("POSITION") ? out.ids["POSITION"] : -1;
    if (!strict_order && index_id >= 0 && pos_id >= 0) {
        std::vector<float> index_values = probed.attributes[index_id];
        probed.attributes.erase(index_id);
        probed.components.erase(index_id);
        out.decoded = probed;
        probed.attributes[index_id] = std::move(index_values);
    } else if (index_id < 0 || pos_id < 0 || probed.point_count != out.decoded.point_count) {
        error = "cannot determine the vertex order of the Draco decoder for this mesh";
        return false;
    } else if (probed.indices != out.decoded.indices ||
               probed.attributes[pos_id] != out.decoded.attributes[pos_id]) {
        // With one attribute Draco may traverse differently. Quantisation is per vertex and
        // identical in both encodings, so match points by their decoded position (coincident
        // points are taken in order; they share the position, if not necessarily the targets).
        std::map<std::vector<float>, std::vector<uint32_t>> by_position;
        const std::vector<float>& pp = probed.attributes[pos_id];
        for (uint32_t p = uint32_t(probed.point_count); p-- > 0;)
            by_position[std::vector<float>(pp.begin() + long(p) * 3, pp.begin() + long(p) * 3 + 3)]
                .push_back(p);
        const std::vector<float>& op = out.decoded.attributes[pos_id];
        std::vector<float> remapped(probed.point_count);
        for (size_t p = 0; p < out.decoded.point_count; ++p) {
            auto it = by_position.find(
                std::vector<float>(op.begin() + long(p) * 3, op.begin() + long(p) * 3 + 3));
            if (it == by_position.end() || it->second.empty()) {
                error = "cannot determine the vertex order of the Draco decoder for this mesh";
                return false;
            }
            remapped[p] = probed.attributes[index_id][it->second.back()];
            it->second.pop_back();
        }
        probed.attributes[index_id] = remapped;
    }
    out.point_to_vertex.resize(probed.point_count);
    for (size_t p = 0; p < probed.point_count; ++p) {
        float v = probed.attributes[index_id][p];
        if (!(v >= 0) || size_t(v) >= vertex_count) {
            error = "Draco decoder produced an unknown vertex";
            return false;
        }
        out.point_to_vertex[p] = uint32_t(v);
    }
    return true;
}

} // namespace hdmc::gltf::detail
