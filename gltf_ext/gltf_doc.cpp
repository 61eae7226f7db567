// Reading an untrusted glTF document: the container and JSON (gltf_validate checks every index
// and count first) and accessors as numbers, read and written. The morph primitives built on
// them are in gltf_prim.cpp.

#include "gltf_doc.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <set>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "draco_io.h"
#include "files.h"
#include "gltf_validate.h"

namespace hdmc::gltf::detail {

std::string prim_name(size_t m, size_t p) {
    return "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
}

// ------------------------------------------------------------------------------------------------
// Loading

// Images stay encoded (PNG/JPEG bytes): we never decode or re-encode them.
bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
    image->image.assign(bytes, bytes + size);
    image->as_is = true;
    return true;
}

bool keep_image_uri(const std::string*, const std::string*, const tinygltf::Image* image, bool,
                    std::string* out_uri, void*) {
    *out_uri = image->uri;
    return true;
}

uint32_t le32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
void put32(std::vector<uint8_t>& v, uint32_t x) {
    for (int i = 0; i < 4; ++i)
        v.push_back(uint8_t(x >> (8 * i)));
}

std::string base_dir_of(const std::string& path) {
    size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::vector<uint8_t> make_glb(std::string json_text, const uint8_t* bin, size_t bin_size) {
    while (json_text.size() % 4)
        json_text.push_back(' ');
    size_t padded = bin ? (bin_size + 3) & ~size_t(3) : 0;
    std::vector<uint8_t> out = {'g', 'l', 'T', 'F'};
    out.reserve(12 + 8 + json_text.size() + (bin ? 8 + padded : 0));
    put32(out, 2);
    put32(out, uint32_t(12 + 8 + json_text.size() + (bin ? 8 + padded : 0)));
    put32(out, uint32_t(json_text.size()));
    put32(out, 0x4E4F534A);
    out.insert(out.end(), json_text.begin(), json_text.end());
    if (bin) {
        put32(out, uint32_t(padded));
        put32(out, 0x004E4942);
        out.insert(out.end(), bin, bin + bin_size);
        out.resize(out.size() + padded - bin_size, 0);
    }
    return out;
}

// Reads and checks the container and the JSON ourselves first: tinygltf's messages do not name
// byte positions, and it refuses index accessors without a bufferView, which every
// KHR_draco_mesh_compression primitive (and every HDMC stream-base one) has. Those `indices` are
// taken out here and put back after tinygltf has parsed the rest.
Doc load_doc(const std::string& path, const Limits& limits) {
    Doc d;
    d.file = path;
    d.limits = limits;
    std::vector<uint8_t> bytes;
    files::ReadResult read = files::read_regular(path, limits.max_memory, bytes);
    if (read.refusal == files::Refusal::folder) d.fail("is a folder, not a glTF file");
    if (read.refusal == files::Refusal::too_large)
        d.fail("the file has " + std::to_string(read.size) + " bytes, over the memory budget (" +
               std::to_string(limits.max_memory) + " bytes)");
    if (read.refusal != files::Refusal::none) d.fail(files::reason(read));
    d.in_bytes = bytes.size();

    bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    std::string json_text;
    std::vector<uint8_t> bin;
    bool has_bin = false;
    if (glb) {
        if (bytes.size() < 20) d.fail("GLB header truncated");
        if (le32(&bytes[4]) != 2)
            d.fail("GLB version " + std::to_string(le32(&bytes[4])) + " (only 2 is glTF 2.0)");
        size_t length = le32(&bytes[8]);
        if (length > bytes.size())
            d.fail("GLB truncated: header says " + std::to_string(length) + " bytes, file has " +
                   std::to_string(bytes.size()));
        size_t pos = 12;
        bool first = true;
        while (pos + 8 <= length) {
            size_t chunk = le32(&bytes[pos]);
            uint32_t type = le32(&bytes[pos + 4]);
            if (chunk > length - pos - 8)
                d.fail("GLB chunk at byte " + std::to_string(pos) +
                       " runs past the end of the file");
            const char* data = reinterpret_cast<const char*>(&bytes[pos + 8]);
            if (first && type != 0x4E4F534A) d.fail("GLB: first chunk is not JSON");
            if (type == 0x4E4F534A && first) json_text.assign(data, chunk);
            if (type == 0x004E4942 && !has_bin) {
                bin.assign(bytes.begin() + long(pos + 8), bytes.begin() + long(pos + 8 + chunk));
                has_bin = true;
            }
            first = false;
            pos += 8 + chunk;
        }
        if (first) d.fail("GLB has no JSON chunk");
    } else {
        json_text.assign(bytes.begin(), bytes.end());
    }
    std::vector<uint8_t>().swap(bytes); // a large file is not held three times while parsing
    d.json_bytes = json_text.size();

    // Before any parser recurses: the JSON parser, tinygltf and the serialiser all do.
    int depth = detail::json_depth(json_text.data(), json_text.size(), limits.max_json_depth);
    if (depth > limits.max_json_depth)
        d.fail("JSON nested deeper than " + std::to_string(limits.max_json_depth) + " levels");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(json_text);
    } catch (const std::exception& e) {
        d.fail("bad JSON: " + files::one_line(e.what(), 160));
    }
    if (!j.is_object()) d.fail("bad JSON: the top level is not an object");
    if (!j.contains("asset") || !j["asset"].is_object() || !j["asset"].contains("version") ||
        !j["asset"]["version"].is_string())
        d.fail("asset.version missing: not a glTF 2.0 file");
    if (j["asset"]["version"].get<std::string>().compare(0, 2, "2.") != 0)
        d.fail("asset.version is " + files::quoted(j["asset"]["version"].get<std::string>()) +
               ", not 2.x");

    std::string problem = detail::validate_document(j, limits.max_memory, glb);
    if (!problem.empty()) d.fail(problem);

    std::map<std::pair<size_t, size_t>, int> draco_indices;
    if (j.contains("meshes") && j["meshes"].is_array()) {
        for (size_t m = 0; m < j["meshes"].size(); ++m) {
            nlohmann::json& mesh = j["meshes"][m];
            if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array())
                continue;
            for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
                nlohmann::json& prim = mesh["primitives"][p];
                // Validated: indices is an accessor index. Without a bufferView an extension
                // (Draco, or an HDMC stream that supplies the base) gives the indices.
                if (!prim.contains("indices") ||
                    j["accessors"][prim["indices"].get<size_t>()].contains("bufferView"))
                    continue;
                draco_indices[{m, p}] = prim["indices"].get<int>();
                prim.erase("indices");
            }
        }
    }

    hide_meshopt_fallbacks(j);
    size_t spent = has_bin ? bin.size() : 0;
    Resources resources;
    read_resources(d, j, base_dir_of(path), resources, spent);
    tinygltf::FsCallbacks fs = resource_callbacks(resources);
    std::string patched = j.dump();
    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks(fs);
    loader.SetImageLoader(keep_image_bytes, nullptr);
    std::string err, warn;
    bool ok;
    if (glb) {
        std::vector<uint8_t> rebuilt =
            make_glb(patched, has_bin ? bin.data() : nullptr, has_bin ? bin.size() : 0);
        std::vector<uint8_t>().swap(bin); // tinygltf copies the chunk: two copies, not three
        ok = loader.LoadBinaryFromMemory(&d.model, &err, &warn, rebuilt.data(),
                                         unsigned(rebuilt.size()), base_dir_of(path));
    } else {
        ok = loader.LoadASCIIFromString(&d.model, &err, &warn, patched.data(),
                                        unsigned(patched.size()), base_dir_of(path));
    }
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == ' '))
            err.pop_back();
        std::replace(err.begin(), err.end(), '\n', ';');
        d.fail(err.empty() ? std::string("tinygltf could not load the file")
                           : files::one_line(err, 200));
    }
    decode_meshopt_views(d, j);
    // tinygltf skips what it cannot parse instead of failing; whatever it skipped would vanish
    // from the output, so the counts must match the JSON's.
    auto same = [&](const char* what, size_t parsed, const nlohmann::json& o, const char* key) {
        size_t in_file = o.is_object() && o.contains(key) ? o[key].size() : 0;
        if (parsed != in_file)
            d.fail(std::string(what) + key + ": " + std::to_string(in_file) +
                   " in the file, tinygltf read " + std::to_string(parsed));
    };
    const tinygltf::Model& md = d.model;
    same("", md.accessors.size(), j, "accessors");
    same("", md.animations.size(), j, "animations");
    same("", md.bufferViews.size(), j, "bufferViews");
    same("", md.images.size(), j, "images");
    same("", md.materials.size(), j, "materials");
    same("", md.meshes.size(), j, "meshes");
    same("", md.nodes.size(), j, "nodes");
    same("", md.scenes.size(), j, "scenes");
    same("", md.skins.size(), j, "skins");
    same("", md.textures.size(), j, "textures");
    for (size_t a = 0; a < md.animations.size(); ++a) {
        std::string w = "animations[" + std::to_string(a) + "].";
        same(w.c_str(), md.animations[a].channels.size(), j["animations"][a], "channels");
        same(w.c_str(), md.animations[a].samplers.size(), j["animations"][a], "samplers");
    }
    for (size_t m = 0; m < md.meshes.size(); ++m) {
        std::string w = "meshes[" + std::to_string(m) + "].";
        same(w.c_str(), md.meshes[m].primitives.size(), j["meshes"][m], "primitives");
        for (size_t p = 0; p < md.meshes[m].primitives.size(); ++p)
            same((w + "primitives[" + std::to_string(p) + "].").c_str(),
                 md.meshes[m].primitives[p].targets.size(), j["meshes"][m]["primitives"][p],
                 "targets");
    }
    // Sparse indices are data, not JSON: checked here for every accessor, also those this layer
    // only passes through (an animation's), so no output carries an index past its count.
    for (size_t a = 0; a < md.accessors.size(); ++a) {
        const tinygltf::Accessor& acc = md.accessors[a];
        if (!acc.sparse.isSparse) continue;
        std::string w = "accessors[" + std::to_string(a) + "].sparse.indices";
        int ict = acc.sparse.indices.componentType;
        size_t sc = size_t(acc.sparse.count), cs = component_size(ict), length = 0;
        const uint8_t* p = view_bytes(d, acc.sparse.indices.bufferView, w, &length);
        size_t offset = size_t(acc.sparse.indices.byteOffset);
        if (offset > length || sc * cs > length - offset) d.fail(w + ": past its bufferView");
        for (size_t i = 0; i < sc; ++i) {
            uint32_t v = 0;
            std::memcpy(&v, p + offset + i * cs, cs); // little-endian low bytes
            if (v >= acc.count)
                d.fail(w + "[" + std::to_string(i) + "]: " + std::to_string(v) + " >= count " +
                       std::to_string(acc.count));
        }
    }
    // Float data must be finite (glTF 2.0, 3.6.2.4); checked in place for every accessor, also
    // those passed through untouched, so an output never carries a NaN the reader then refuses.
    for (size_t a = 0; a < md.accessors.size(); ++a) {
        const tinygltf::Accessor& acc = md.accessors[a];
        if (acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) continue;
        std::string w = "accessors[" + std::to_string(a) + "]";
        size_t n = size_t(type_components(acc.type)), elem = n * 4;
        auto scan = [&](int view, size_t offset, size_t count, size_t stride, const char* part) {
            size_t length = 0;
            const uint8_t* p = view_bytes(d, view, w, &length);
            if (count && (offset > length || (count - 1) * stride + elem > length - offset))
                d.fail(w + part + ": past its bufferView");
            for (size_t i = 0; i < count; ++i)
                for (size_t c = 0; c < n; ++c) {
                    float v;
                    std::memcpy(&v, p + offset + i * stride + c * 4, 4);
                    if (!std::isfinite(v))
                        d.fail(w + part + ": element " + std::to_string(i) + " is not finite");
                }
        };
        if (acc.bufferView >= 0) {
            size_t stride = size_t(md.bufferViews[size_t(acc.bufferView)].byteStride);
            scan(acc.bufferView, acc.byteOffset, acc.count, stride ? stride : elem, "");
        }
        if (acc.sparse.isSparse)
            scan(acc.sparse.values.bufferView, size_t(acc.sparse.values.byteOffset),
                 size_t(acc.sparse.count), elem, ".sparse.values");
    }
    for (const auto& kv : draco_indices) {
        if (kv.first.first < d.model.meshes.size() &&
            kv.first.second < d.model.meshes[kv.first.first].primitives.size())
            d.model.meshes[kv.first.first].primitives[kv.first.second].indices = kv.second;
    }
    // A JSON-level check tinygltf does not make: every buffer holds byteLength bytes.
    for (size_t b = 0; b < d.model.buffers.size(); ++b) {
        int64_t declared = j["buffers"][b].value("byteLength", int64_t(-1));
        if (declared >= 0 && d.model.buffers[b].data.size() < size_t(declared))
            d.fail("buffers[" + std::to_string(b) + "]: byteLength " + std::to_string(declared) +
                   " but only " + std::to_string(d.model.buffers[b].data.size()) +
                   " bytes are present");
    }
    d.original = std::move(j);
    return d;
}

// ------------------------------------------------------------------------------------------------
// Accessors

size_t component_size(int ct) {
    switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return 4;
    }
    return 0;
}

int type_components(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR:
        return 1;
    case TINYGLTF_TYPE_VEC2:
        return 2;
    case TINYGLTF_TYPE_VEC3:
        return 3;
    case TINYGLTF_TYPE_VEC4:
        return 4;
    case TINYGLTF_TYPE_MAT2:
        return 4;
    case TINYGLTF_TYPE_MAT3:
        return 9;
    case TINYGLTF_TYPE_MAT4:
        return 16;
    }
    return 0;
}

double read_component(const uint8_t* p, int ct, bool normalized) {
    switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        int8_t v;
        std::memcpy(&v, p, 1);
        return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
    default: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
    }
    }
}

// The bytes of a bufferView, checked against its buffer.
const uint8_t* view_bytes(const Doc& d, int view, const std::string& where, size_t* length) {
    const tinygltf::Model& m = d.model;
    if (view < 0 || size_t(view) >= m.bufferViews.size())
        d.fail(where + ": bufferView " + std::to_string(view) + " out of range");
    auto pend = d.pending.find(view);
    if (pend != d.pending.end()) {
        *length = pend->second.size();
        return pend->second.data();
    }
    const tinygltf::BufferView& bv = m.bufferViews[size_t(view)];
    std::string vw = "bufferViews[" + std::to_string(view) + "]";
    if (bv.buffer < 0 || size_t(bv.buffer) >= m.buffers.size())
        d.fail(vw + ": buffer " + std::to_string(bv.buffer) + " out of range");
    const std::vector<unsigned char>& data = m.buffers[size_t(bv.buffer)].data;
    if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
        d.fail(vw + ": bytes " + std::to_string(bv.byteOffset) + ".." +
               std::to_string(bv.byteOffset + bv.byteLength) + " are past the end of buffers[" +
               std::to_string(bv.buffer) + "] (" + std::to_string(data.size()) + " bytes)");
    *length = bv.byteLength;
    return data.data() + bv.byteOffset;
}

// Reads count elements of `components` components from a bufferView.
void read_elements(const Doc& d, int view, size_t offset, size_t count, int components, int ct,
                   bool normalized, bool tight, const std::string& where, double* out) {
    size_t length = 0;
    const uint8_t* bytes = view_bytes(d, view, where, &length);
    size_t elem = component_size(ct) * size_t(components);
    size_t stride = tight ? elem : size_t(d.model.bufferViews[size_t(view)].byteStride);
    if (stride == 0) stride = elem;
    if (stride < elem)
        d.fail(where + ": byteStride " + std::to_string(stride) + " is smaller than an element (" +
               std::to_string(elem) + " bytes)");
    if (count == 0) return;
    if (offset > length || (count - 1) > (length - offset) / stride ||
        (count - 1) * stride + elem > length - offset)
        d.fail(where + ": " + std::to_string(count) + " elements from byte " +
               std::to_string(offset) + " do not fit in bufferViews[" + std::to_string(view) +
               "] (" + std::to_string(length) + " bytes)");
    for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < components; ++c)
            out[i * size_t(components) + size_t(c)] = read_component(
                bytes + offset + i * stride + size_t(c) * component_size(ct), ct, normalized);
}

const tinygltf::Accessor& accessor_at(const Doc& d, int index, const std::string& where) {
    if (index < 0 || size_t(index) >= d.model.accessors.size())
        d.fail(where + ": accessor " + std::to_string(index) + " out of range");
    return d.model.accessors[size_t(index)];
}

// Reads an accessor (bufferView, zeros without one, sparse substitution) as doubles.
std::vector<double> read_accessor(const Doc& d, int index, const std::string& where,
                                  int want_type) {
    const tinygltf::Accessor& a = accessor_at(d, index, where);
    std::string aw = where + " (accessors[" + std::to_string(index) + "])";
    int n = type_components(a.type);
    if (n == 0 || component_size(a.componentType) == 0)
        d.fail(aw + ": unknown type or componentType");
    if (want_type >= 0 && a.type != want_type)
        d.fail(aw + ": has " + std::to_string(n) + " components, expected " +
               std::to_string(type_components(want_type)));
    check_budget(d, double(a.count) * n * sizeof(double), aw);
    std::vector<double> out(a.count * size_t(n), 0.0);
    if (a.bufferView >= 0)
        read_elements(d, a.bufferView, a.byteOffset, a.count, n, a.componentType, a.normalized,
                      false, aw, out.data());
    if (a.sparse.isSparse) {
        size_t sc = size_t(std::max(a.sparse.count, 0));
        if (a.sparse.count < 1 || sc > a.count)
            d.fail(aw + ".sparse: count " + std::to_string(a.sparse.count) + " not in [1, " +
                   std::to_string(a.count) + "]");
        int ict = a.sparse.indices.componentType;
        if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
            ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            d.fail(aw + ".sparse.indices: componentType " + std::to_string(ict) +
                   " is not an unsigned integer type");
        std::vector<double> idx(sc), val(sc * size_t(n));
        read_elements(d, a.sparse.indices.bufferView,
                      size_t(std::max(a.sparse.indices.byteOffset, 0)), sc, 1, ict, false, true,
                      aw + ".sparse.indices", idx.data());
        read_elements(d, a.sparse.values.bufferView,
                      size_t(std::max(a.sparse.values.byteOffset, 0)), sc, n, a.componentType,
                      a.normalized, true, aw + ".sparse.values", val.data());
        for (size_t i = 0; i < sc; ++i) {
            if (idx[i] >= double(a.count))
                d.fail(aw + ".sparse.indices[" + std::to_string(i) + "]: " +
                       std::to_string(size_t(idx[i])) + " >= count " + std::to_string(a.count));
            for (int c = 0; c < n; ++c)
                out[size_t(idx[i]) * size_t(n) + size_t(c)] = val[i * size_t(n) + size_t(c)];
        }
    }
    for (double v : out)
        if (!std::isfinite(v)) d.fail(aw + ": holds a non-finite value");
    return out;
}

std::vector<float> to_float(const std::vector<double>& v) {
    return std::vector<float>(v.begin(), v.end());
}

// Encodes floats in an accessor's componentType (KHR_mesh_quantization rules: round to
// nearest, clamp; normalized types scale first). Returns the stored values for min/max.
std::vector<uint8_t> pack_components(const std::vector<float>& v, int ct, bool normalized,
                                     std::vector<double>& stored) {
    size_t cs = component_size(ct);
    std::vector<uint8_t> out(v.size() * cs);
    stored.resize(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
        uint8_t* p = &out[i * cs];
        auto integer = [&](double scale, double lo, double hi) {
            double x = std::min(hi, std::max(lo, std::round(double(v[i]) * scale)));
            stored[i] = x;
            return x;
        };
        switch (ct) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            int8_t x = int8_t(integer(normalized ? 127 : 1, -128, 127));
            std::memcpy(p, &x, 1);
            break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
            uint8_t x = uint8_t(integer(normalized ? 255 : 1, 0, 255));
            std::memcpy(p, &x, 1);
            break;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t x = int16_t(integer(normalized ? 32767 : 1, -32768, 32767));
            std::memcpy(p, &x, 2);
            break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t x = uint16_t(integer(normalized ? 65535 : 1, 0, 65535));
            std::memcpy(p, &x, 2);
            break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t x = uint32_t(integer(1, 0, 4294967295.0));
            std::memcpy(p, &x, 4);
            break;
        }
        default:
            std::memcpy(p, &v[i], 4);
            stored[i] = v[i];
            break;
        }
    }
    return out;
}

void set_min_max(tinygltf::Accessor& a, const std::vector<double>& stored, int n) {
    a.minValues.assign(size_t(n), std::numeric_limits<double>::infinity());
    a.maxValues.assign(size_t(n), -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < stored.size(); ++i) {
        size_t c = i % size_t(n);
        a.minValues[c] = std::min(a.minValues[c], stored[i]);
        a.maxValues[c] = std::max(a.maxValues[c], stored[i]);
    }
    if (stored.empty()) a.minValues.clear(), a.maxValues.clear();
}

// v rounded to 2 significant decimal digits, away from the bounded values (up or down).
double round_outward(double v, bool up) {
    if (v == 0 || !std::isfinite(v)) return v;
    double scale = std::pow(10.0, 1 - std::floor(std::log10(std::fabs(v))));
    double r = (up ? std::ceil(v * scale) : std::floor(v * scale)) / scale;
    // The division can land a hair inside v; step once more outward if it did.
    if (up ? r < v : r > v) r = (up ? std::ceil(v * scale) + 1 : std::floor(v * scale) - 1) / scale;
    return r;
}

size_t doc_bytes(const Doc& d) {
    // The JSON parsed twice (tinygltf's model, nlohmann's original): about 24 bytes of objects,
    // strings and map nodes per byte of text, measured on files of many small targets.
    return d.json_bytes * 24 + data_bytes(d);
}

size_t data_bytes(const Doc& d) {
    size_t n = 0;
    for (const tinygltf::Buffer& b : d.model.buffers)
        n += b.data.size();
    for (const tinygltf::Image& i : d.model.images)
        n += i.image.size();
    for (const auto& kv : d.pending)
        n += kv.second.size();
    for (const auto& kv : d.meshopt)
        n += kv.second.input.size();
    return n;
}

void check_budget(const Doc& d, double more, const std::string& what) {
    const size_t budget = d.limits.max_memory;
    if (!budget) return;
    double held = double(doc_bytes(d));
    if (held + more <= double(budget)) return;
    d.fail(what + ": needs " + std::to_string(uint64_t(more)) + " bytes more, with " +
           std::to_string(uint64_t(held)) + " held over the memory budget of " +
           std::to_string(budget) + " bytes");
}

int add_pending_view(Doc& d, std::vector<uint8_t> bytes, int target, const std::string& name) {
    tinygltf::BufferView bv;
    bv.buffer = -1;
    bv.byteLength = bytes.size();
    bv.target = target;
    bv.name = name;
    d.model.bufferViews.push_back(bv);
    int index = int(d.model.bufferViews.size() - 1);
    d.pending[index] = std::move(bytes);
    return index;
}

} // namespace hdmc::gltf::detail
