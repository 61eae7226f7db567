// EXT_hdmc_morph_compression: reading, compressing and decompressing glTF morph targets.
//
// tinygltf holds the document; everything that comes from the file (accessors, bufferViews,
// extension Values) is checked here before use, and every message names the glTF object.
// Output files are rebuilt into a single buffer so that removed target data really goes away
// while every other bufferView keeps its bytes (and its alignment modulo 4).

#include "gltf_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <tiny_gltf.h>

#include "draco_io.h"
#include "gltf_validate.h"

namespace hdmc::gltf {

const char* const kExtensionName = "EXT_hdmc_morph_compression";

EncodeOptions::EncodeOptions() {
    hdmc_encode_options_default(&codec);
}

namespace {

constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";
constexpr int kModeTriangles = 4;

std::string prim_name(size_t m, size_t p) {
    return "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
}

// ------------------------------------------------------------------------------------------------
// Loading

// A loaded document. `pending` holds the bytes of bufferViews created by this run (their
// `buffer` is -1 until the output is assembled).
struct Doc {
    std::string file;
    Limits limits;
    tinygltf::Model model;
    size_t in_bytes = 0;
    std::map<int, std::vector<uint8_t>> pending;
    nlohmann::json original; // the input's JSON, for restoring what tinygltf drops

    [[noreturn]] void fail(const std::string& what) const { throw Error(file + ": " + what); }
};

// Images stay encoded (PNG/JPEG bytes): we never decode or re-encode them.
bool is_directory(const std::string& path) {
    struct stat st;
    return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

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

std::vector<uint8_t> make_glb(std::string json_text, const std::vector<uint8_t>* bin) {
    while (json_text.size() % 4)
        json_text.push_back(' ');
    size_t padded = bin ? (bin->size() + 3) & ~size_t(3) : 0;
    std::vector<uint8_t> out;
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    put32(out, 2);
    put32(out, uint32_t(12 + 8 + json_text.size() + (bin ? 8 + padded : 0)));
    put32(out, uint32_t(json_text.size()));
    put32(out, 0x4E4F534A);
    out.insert(out.end(), json_text.begin(), json_text.end());
    if (bin) {
        put32(out, uint32_t(padded));
        put32(out, 0x004E4942);
        out.insert(out.end(), bin->begin(), bin->end());
        out.resize(out.size() + padded - bin->size(), 0);
    }
    return out;
}

// Reads and checks the container and the JSON ourselves first: tinygltf's messages do not name
// byte positions, and it refuses index accessors without a bufferView, which every
// KHR_draco_mesh_compression primitive has. Those `indices` are taken out here and put back
// after tinygltf has parsed the rest.
Doc load_doc(const std::string& path, const Limits& limits) {
    Doc d;
    d.file = path;
    d.limits = limits;
    std::ifstream in(path, std::ios::binary);
    if (!in) d.fail("cannot open");
    if (is_directory(path)) d.fail("is a folder, not a glTF file");
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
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

    // Before any parser recurses: the JSON parser, tinygltf and the serialiser all do.
    int depth = detail::json_depth(json_text.data(), json_text.size(), limits.max_json_depth);
    if (depth > limits.max_json_depth)
        d.fail("JSON nested deeper than " + std::to_string(limits.max_json_depth) + " levels");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(json_text);
    } catch (const std::exception& e) {
        d.fail(std::string("bad JSON: ") + e.what());
    }
    if (!j.is_object()) d.fail("bad JSON: the top level is not an object");
    if (!j.contains("asset") || !j["asset"].is_object() || !j["asset"].contains("version") ||
        !j["asset"]["version"].is_string())
        d.fail("asset.version missing: not a glTF 2.0 file");
    if (j["asset"]["version"].get<std::string>().compare(0, 2, "2.") != 0)
        d.fail("asset.version is " + j["asset"]["version"].get<std::string>() + ", not 2.x");

    std::string problem = detail::validate_document(j, limits.max_memory);
    if (!problem.empty()) d.fail(problem);

    std::map<std::pair<size_t, size_t>, int> draco_indices;
    if (j.contains("meshes") && j["meshes"].is_array()) {
        for (size_t m = 0; m < j["meshes"].size(); ++m) {
            nlohmann::json& mesh = j["meshes"][m];
            if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array())
                continue;
            for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
                nlohmann::json& prim = mesh["primitives"][p];
                if (!prim.is_object() || !prim.contains("extensions") ||
                    !prim["extensions"].is_object() ||
                    !prim["extensions"].contains(kDracoExtension) || !prim.contains("indices"))
                    continue;
                if (!prim["indices"].is_number_integer())
                    d.fail(prim_name(m, p) + ".indices: not an integer");
                draco_indices[{m, p}] = prim["indices"].get<int>();
                prim.erase("indices");
            }
        }
    }

    std::string patched = j.dump();
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(keep_image_bytes, nullptr);
    std::string err, warn;
    bool ok;
    if (glb) {
        std::vector<uint8_t> rebuilt = make_glb(patched, has_bin ? &bin : nullptr);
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
        d.fail(err.empty() ? std::string("tinygltf could not load the file") : err);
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
    if (d.limits.max_memory && double(a.count) * n * sizeof(double) > double(d.limits.max_memory))
        d.fail(aw + ": " + std::to_string(a.count) + " elements are over the memory budget");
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

// v rounded to 4 significant decimal digits, away from the bounded values (up or down).
double round_outward(double v, bool up) {
    if (v == 0 || !std::isfinite(v)) return v;
    double scale = std::pow(10.0, 3 - std::floor(std::log10(std::fabs(v))));
    double r = (up ? std::ceil(v * scale) : std::floor(v * scale)) / scale;
    // The division can land a hair inside v; step once more outward if it did.
    if (up ? r < v : r > v) r = (up ? std::ceil(v * scale) + 1 : std::floor(v * scale) - 1) / scale;
    return r;
}

int add_pending_view(Doc& d, std::vector<uint8_t> bytes, int target, const std::string& name = "") {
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

// ------------------------------------------------------------------------------------------------
// Extension objects (typed, checked)

struct HdmcExt {
    int buffer_view = -1;
};

HdmcExt parse_hdmc_ext(const Doc& d, const tinygltf::Value& v, const std::string& where) {
    std::string w = where + ".extensions." + kExtensionName;
    if (!v.IsObject()) d.fail(w + ": not an object");
    if (!v.Has("bufferView") || !v.Get("bufferView").IsNumber())
        d.fail(w + ".bufferView: missing or not a number");
    double bv = v.Get("bufferView").GetNumberAsDouble();
    if (bv != std::floor(bv) || bv < 0 || bv >= double(d.model.bufferViews.size()))
        d.fail(w + ".bufferView: " + std::to_string(bv) + " out of range");
    return HdmcExt{int(bv)};
}

struct DracoExt {
    int buffer_view = -1;
    std::map<std::string, int> attributes;
};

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

struct Prim {
    size_t mesh = 0, prim = 0;
    std::string where;
    size_t V = 0, T = 0;
    std::vector<float> base; // V * 3
    std::vector<uint32_t> indices;
    std::vector<int> target_position; // accessor per target, -1 when the target has no POSITION
    bool draco = false, hdmc = false;
    DracoExt draco_ext;
    HdmcExt hdmc_ext;
};

bool has_position_target(const tinygltf::Primitive& p) {
    for (const auto& t : p.targets)
        if (t.count("POSITION")) return true;
    return false;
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
    } else {
        if (pa.type != TINYGLTF_TYPE_VEC3) d.fail(r.where + ".attributes.POSITION: not VEC3");
        r.base = to_float(
            read_accessor(d, pos->second, r.where + ".attributes.POSITION", TINYGLTF_TYPE_VEC3));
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
        r.hdmc_ext = parse_hdmc_ext(d, h->second, r.where);
    }
    return r;
}

// Absolute frames: frame 0 = base, frame t + 1 = base + target t (read from the accessors).
std::vector<float> read_frames(const Doc& d, const Prim& r) {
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
            out.push_back(read_prim(d, m, p));
        }
    return out;
}

void check_stream(const Doc& d, const Prim& r, const uint8_t* bytes, size_t length,
                  hdmc_stream_info& info) {
    std::string w = r.where + ".extensions." + kExtensionName;
    hdmc_result res = hdmc_read_info(&info, bytes, length);
    if (res != HDMC_OK) d.fail(w + ": " + hdmc_result_message(res));
    if (info.vertex_count != r.V || info.frame_count != r.T + 1)
        d.fail(w + ": the stream has " + std::to_string(info.frame_count) + " frames of " +
               std::to_string(info.vertex_count) + " vertices, the primitive needs " +
               std::to_string(r.T + 1) + " (base + " + std::to_string(r.T) + " targets) of " +
               std::to_string(r.V));
}

} // namespace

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
    std::vector<float> frame(n);
    for (size_t t = 0; t < target_count && res == HDMC_OK; ++t) {
        res = hdmc_decoder_decode_frame(dec, uint32_t(t + 1), frame.data(), n);
        for (size_t i = 0; i < n && res == HDMC_OK; ++i)
            deltas[t * n + i] = frame[i] - base[i];
    }
    hdmc_decoder_destroy(dec);
    if (res != HDMC_OK) throw Error(where + ": " + hdmc_result_message(res));
}

namespace {

// The stream of an EXT_hdmc_morph_compression primitive: checked against the primitive's counts,
// and decoded into target deltas unless deltas is null. Returns the stream's bytes.
std::pair<const uint8_t*, size_t> prim_stream(const Doc& d, const Prim& r, hdmc_stream_info& info,
                                              std::vector<float>* deltas) {
    std::string w = r.where + ".extensions." + kExtensionName;
    size_t length = 0;
    const uint8_t* bytes = view_bytes(d, r.hdmc_ext.buffer_view, w, &length);
    check_stream(d, r, bytes, length, info);
    if (deltas) {
        try {
            decode_morph_stream(*deltas, bytes, length, r.base.data(), r.V, r.T, w);
        } catch (const Error& e) {
            d.fail(e.what());
        }
    }
    return {bytes, length};
}

void decode_prim_stream(const Doc& d, const Prim& r, std::vector<float>& deltas) {
    hdmc_stream_info info;
    prim_stream(d, r, info, &deltas);
}

// ------------------------------------------------------------------------------------------------
// Output assembly

// Every bufferView the document still uses, by the references this layer knows.
void mark_views(const Doc& d, std::vector<bool>& used) {
    const tinygltf::Model& m = d.model;
    used.assign(m.bufferViews.size(), false);
    auto mark = [&](int v) {
        if (v >= 0 && size_t(v) < used.size()) used[size_t(v)] = true;
    };
    for (const auto& a : m.accessors) {
        mark(a.bufferView);
        if (a.sparse.isSparse) mark(a.sparse.indices.bufferView), mark(a.sparse.values.bufferView);
    }
    for (const auto& img : m.images)
        mark(img.bufferView);
    for (size_t mi = 0; mi < m.meshes.size(); ++mi)
        for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); ++pi)
            for (const char* name : {kDracoExtension, kExtensionName}) {
                auto it = m.meshes[mi].primitives[pi].extensions.find(name);
                if (it != m.meshes[mi].primitives[pi].extensions.end() && it->second.IsObject() &&
                    it->second.Has("bufferView") && it->second.Get("bufferView").IsNumber())
                    mark(int(it->second.Get("bufferView").GetNumberAsDouble()));
            }
}

void remap_ext_view(tinygltf::Value& v, const std::vector<int>& remap) {
    if (!v.IsObject() || !v.Has("bufferView") || !v.Get("bufferView").IsNumber()) return;
    int old = int(v.Get("bufferView").GetNumberAsDouble());
    tinygltf::Value::Object o = v.Get<tinygltf::Value::Object>();
    o["bufferView"] =
        tinygltf::Value(old >= 0 && size_t(old) < remap.size() ? remap[size_t(old)] : -1);
    v = tinygltf::Value(std::move(o));
}

std::string sniff_mime(const std::vector<unsigned char>& b) {
    if (b.size() >= 8 && b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G')
        return "image/png";
    if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8) return "image/jpeg";
    if (b.size() >= 12 && std::memcmp(&b[8], "WEBP", 4) == 0) return "image/webp";
    if (b.size() >= 12 && std::memcmp(&b[4], "ftypktx", 0) == 0 && b[0] == 0xAB)
        return "image/ktx2";
    return "";
}

void restore_extras(const nlohmann::json& orig, nlohmann::json& out) {
    if (orig.is_object() && out.is_object()) {
        for (auto it = orig.begin(); it != orig.end(); ++it) {
            if (it.key() == "extras")
                out["extras"] = it.value();
            else if (out.contains(it.key()))
                restore_extras(it.value(), out[it.key()]);
        }
    } else if (orig.is_array() && out.is_array()) {
        for (size_t i = 0; i < std::min(orig.size(), out.size()); ++i)
            restore_extras(orig[i], out[i]);
    }
}

// A bufferView whose accessors were partly replaced (gltfpack puts the base POSITION and every
// target in one view) would keep the replaced targets' bytes. Views referenced only by plain
// accessors and not fully covered by them give each accessor a view of its own bytes.
void split_partly_used_views(Doc& d) {
    tinygltf::Model& m = d.model;
    std::vector<bool> other(m.bufferViews.size(), false); // referenced by something else
    std::vector<size_t> covered(m.bufferViews.size(), 0);
    auto mark_other = [&](int v) {
        if (v >= 0 && size_t(v) < other.size()) other[size_t(v)] = true;
    };
    for (const auto& img : m.images)
        mark_other(img.bufferView);
    for (const auto& a : m.accessors)
        if (a.sparse.isSparse)
            mark_other(a.sparse.indices.bufferView), mark_other(a.sparse.values.bufferView);
    for (const auto& mesh : m.meshes)
        for (const auto& pr : mesh.primitives)
            for (const char* name : {kDracoExtension, kExtensionName}) {
                auto it = pr.extensions.find(name);
                if (it != pr.extensions.end() && it->second.IsObject() &&
                    it->second.Has("bufferView") && it->second.Get("bufferView").IsNumber())
                    mark_other(int(it->second.Get("bufferView").GetNumberAsDouble()));
            }
    auto span = [&](const tinygltf::Accessor& a) {
        size_t elem = component_size(a.componentType) * size_t(type_components(a.type));
        size_t stride = m.bufferViews[size_t(a.bufferView)].byteStride;
        return a.count ? (a.count - 1) * (stride ? stride : elem) + elem : 0;
    };
    for (const auto& a : m.accessors)
        if (a.bufferView >= 0 && size_t(a.bufferView) < m.bufferViews.size())
            covered[size_t(a.bufferView)] += span(a);
    size_t views = m.bufferViews.size();
    for (auto& a : m.accessors) {
        int v = a.bufferView;
        if (v < 0 || size_t(v) >= views || other[size_t(v)] || d.pending.count(v)) continue;
        const tinygltf::BufferView bv = m.bufferViews[size_t(v)];
        if (covered[size_t(v)] >= bv.byteLength) continue; // fully used (or overlapping): keep
        size_t length = 0;
        const uint8_t* bytes = view_bytes(d, v, "bufferViews[" + std::to_string(v) + "]", &length);
        size_t n = span(a);
        if (a.byteOffset > length || n > length - a.byteOffset) continue; // reported elsewhere
        // A strided view holds whole strides (three.js reads count * stride bytes): pad the last.
        std::vector<uint8_t> own(bytes + a.byteOffset, bytes + a.byteOffset + n);
        if (bv.byteStride) own.resize(a.count * bv.byteStride, 0);
        int fresh = add_pending_view(d, std::move(own), bv.target, bv.name);
        m.bufferViews[size_t(fresh)].byteStride = bv.byteStride;
        a.bufferView = fresh;
        a.byteOffset = 0;
    }
}

// Rebuilds the document into one buffer holding exactly the used bufferViews and serialises it.
std::vector<uint8_t> assemble(Doc& d, bool glb) {
    tinygltf::Model& m = d.model;
    split_partly_used_views(d);
    // Images go into bufferViews: the output stands alone whatever folder it is written to.
    for (size_t i = 0; i < m.images.size(); ++i) {
        tinygltf::Image& img = m.images[i];
        if (img.bufferView >= 0 || img.image.empty()) continue;
        std::string mime = img.mimeType.empty() ? sniff_mime(img.image) : img.mimeType;
        if (mime.empty()) continue; // unknown format: keep its uri
        img.mimeType = mime;
        img.bufferView =
            add_pending_view(d, std::vector<uint8_t>(img.image.begin(), img.image.end()), 0);
        img.uri.clear();
    }
    std::vector<bool> used;
    mark_views(d, used);
    std::vector<int> remap(m.bufferViews.size(), -1);
    std::vector<tinygltf::BufferView> views;
    std::vector<uint8_t> data;
    for (size_t v = 0; v < m.bufferViews.size(); ++v) {
        if (!used[v]) continue;
        size_t length = 0;
        const uint8_t* bytes =
            view_bytes(d, int(v), "bufferViews[" + std::to_string(v) + "]", &length);
        tinygltf::BufferView bv = m.bufferViews[v];
        size_t align = d.pending.count(int(v)) ? 0 : bv.byteOffset % 4;
        while (data.size() % 4 != align)
            data.push_back(0);
        bv.buffer = 0;
        bv.byteOffset = data.size();
        bv.byteLength = length;
        data.insert(data.end(), bytes, bytes + length);
        remap[v] = int(views.size());
        views.push_back(bv);
    }
    while (data.size() % 4)
        data.push_back(0);
    // load_doc has range-checked every index; views this layer added are in range by
    // construction. A miss here is a bug in this file, not bad input.
    auto moved = [&](int v, const std::string& what) {
        if (v < 0 || size_t(v) >= remap.size() || remap[size_t(v)] < 0)
            throw Error(d.file + ": internal error: " + what + " names bufferView " +
                        std::to_string(v) + " of " + std::to_string(remap.size()));
        return remap[size_t(v)];
    };
    for (size_t i = 0; i < m.accessors.size(); ++i) {
        tinygltf::Accessor& a = m.accessors[i];
        std::string w = "accessors[" + std::to_string(i) + "]";
        if (a.bufferView >= 0) a.bufferView = moved(a.bufferView, w);
        if (a.sparse.isSparse) {
            a.sparse.indices.bufferView = moved(a.sparse.indices.bufferView, w + ".sparse.indices");
            a.sparse.values.bufferView = moved(a.sparse.values.bufferView, w + ".sparse.values");
        }
    }
    for (size_t i = 0; i < m.images.size(); ++i)
        if (m.images[i].bufferView >= 0)
            m.images[i].bufferView =
                moved(m.images[i].bufferView, "images[" + std::to_string(i) + "]");
    for (auto& mesh : m.meshes)
        for (auto& pr : mesh.primitives)
            for (const char* name : {kDracoExtension, kExtensionName}) {
                auto it = pr.extensions.find(name);
                if (it != pr.extensions.end()) remap_ext_view(it->second, remap);
            }
    m.bufferViews = views;
    std::string buffer_name = m.buffers.empty() ? std::string() : m.buffers[0].name;
    m.buffers.clear();
    if (!data.empty()) {
        tinygltf::Buffer b;
        b.name = buffer_name;
        b.data = std::move(data);
        m.buffers.push_back(std::move(b));
    }
    d.pending.clear();

    tinygltf::TinyGLTF writer;
    writer.SetImageWriter(keep_image_uri, nullptr);
    std::ostringstream os;
    if (!writer.WriteGltfSceneToStream(&m, os, !glb, glb))
        throw Error(d.file + ": cannot serialise the output");
    std::string s = os.str();
    if (d.original.is_null()) return std::vector<uint8_t>(s.begin(), s.end());

    // tinygltf drops some extras (empty objects inside them, for one); objects keep their
    // indices except bufferViews and buffers, so the input's extras are put back verbatim.
    nlohmann::json j;
    std::vector<uint8_t> bin;
    bool has_bin = false;
    if (glb) {
        const uint8_t* p = reinterpret_cast<const uint8_t*>(s.data());
        size_t json_len = le32(p + 12);
        j = nlohmann::json::parse(s.begin() + 20, s.begin() + long(20 + json_len));
        if (s.size() >= 20 + json_len + 8) {
            size_t bin_len = le32(p + 20 + json_len);
            bin.assign(p + 28 + json_len,
                       p + 28 + json_len +
                           std::min(bin_len, m.buffers.empty() ? 0 : m.buffers[0].data.size()));
            has_bin = true;
        }
    } else {
        j = nlohmann::json::parse(s);
    }
    for (auto it = d.original.begin(); it != d.original.end(); ++it) {
        if (it.key() == "bufferViews" || it.key() == "buffers") continue;
        if (it.key() == "extras")
            j["extras"] = it.value();
        else if (j.contains(it.key()))
            restore_extras(it.value(), j[it.key()]);
    }
    if (glb) return make_glb(j.dump(), has_bin ? &bin : nullptr);
    std::string text = j.dump(2);
    return std::vector<uint8_t>(text.begin(), text.end());
}

void add_unique(std::vector<std::string>& list, const std::string& s) {
    if (std::find(list.begin(), list.end(), s) == list.end()) list.push_back(s);
}
void remove_all(std::vector<std::string>& list, const std::string& s) {
    list.erase(std::remove(list.begin(), list.end(), s), list.end());
}

// How many places refer to each accessor (so a shared target accessor is copied, not cleared).
std::vector<int> accessor_uses(const tinygltf::Model& m) {
    std::vector<int> uses(m.accessors.size(), 0);
    auto use = [&](int a) {
        if (a >= 0 && size_t(a) < uses.size()) ++uses[size_t(a)];
    };
    for (const auto& mesh : m.meshes)
        for (const auto& pr : mesh.primitives) {
            use(pr.indices);
            for (const auto& kv : pr.attributes)
                use(kv.second);
            for (const auto& t : pr.targets)
                for (const auto& kv : t)
                    use(kv.second);
        }
    for (const auto& s : m.skins)
        use(s.inverseBindMatrices);
    for (const auto& an : m.animations)
        for (const auto& s : an.samplers)
            use(s.input), use(s.output);
    for (const auto& n : m.nodes) {
        auto it = n.extensions.find("EXT_mesh_gpu_instancing");
        if (it != n.extensions.end() && it->second.IsObject() && it->second.Has("attributes")) {
            const tinygltf::Value& at = it->second.Get("attributes");
            if (at.IsObject())
                for (const std::string& k : at.Keys())
                    if (at.Get(k).IsNumber()) use(int(at.Get(k).GetNumberAsDouble()));
        }
    }
    return uses;
}

// Writes deltas (V * 3 floats) into target accessor `acc` of the primitive, as plain data or
// (plain == false) as an accessor without bufferView whose min/max describe the decoded data.
void store_target(Doc& d, Prim& r, size_t t, const float* delta, bool plain,
                  std::vector<int>& uses) {
    int acc = r.target_position[t];
    tinygltf::Model& m = d.model;
    if (uses[size_t(acc)] > 1) { // shared with something else: give this target its own copy
        m.accessors.push_back(m.accessors[size_t(acc)]);
        --uses[size_t(acc)];
        acc = int(m.accessors.size() - 1);
        uses.push_back(1);
        m.meshes[r.mesh].primitives[r.prim].targets[t]["POSITION"] = acc;
        r.target_position[t] = acc;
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
        // them for bounds): a few digits instead of 17 per number keep the JSON of a mesh cache,
        // one accessor per frame, small.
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

double diagonal(const std::vector<float>& p) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < p.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], double(p[i]));
        hi[i % 3] = std::max(hi[i % 3], double(p[i]));
    }
    double s = 0;
    for (int a = 0; a < 3; ++a)
        s += p.empty() ? 0 : (hi[a] - lo[a]) * (hi[a] - lo[a]);
    return std::sqrt(s);
}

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
                                   const std::string& where, const std::string& file) {
    std::vector<hdmc_structure> candidates;
    if (o.auto_structure)
        candidates = {HDMC_STRUCTURE_IPP, HDMC_STRUCTURE_IBP, HDMC_STRUCTURE_LTR,
                      HDMC_STRUCTURE_HMOCC, HDMC_STRUCTURE_BASE};
    else
        candidates = {o.codec.structure};
    const size_t T = o.codec.mode == HDMC_MODE_BEST ? indices.size() / 3 : 0;
    std::vector<uint8_t> best, stream(hdmc_encode_bound(V, F, T));
    std::vector<float> r(frames.size());
    for (hdmc_structure s : candidates) {
        hdmc_encode_options c = o.codec;
        c.step = step;
        c.structure = s;
        c.progress = progress_relay;
        c.progress_user = &progress;
        size_t written = 0;
        hdmc_result res = hdmc_encode(stream.data(), stream.size(), &written, frames.data(), V, F,
                                      T ? indices.data() : nullptr, T, &c, r.data(), nullptr);
        progress.done += F;
        if (res != HDMC_OK) throw Error(file + ": " + where + ": " + hdmc_result_message(res));
        if (best.empty() || written < best.size()) {
            best.assign(stream.begin(), stream.begin() + long(written));
            recon = r;
            chosen = s;
        }
    }
    return best;
}

// Replaces the primitive's base with a KHR_draco_mesh_compression one; returns the decoded
// point -> input vertex map and updates r (base, V, indices) to the decoded mesh.
std::vector<uint32_t> make_draco_base(Doc& d, Prim& r, const EncodeOptions& o,
                                      std::vector<int>& uses) {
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
    std::string error;
    if (!detail::draco_encode(attrs, r.V, r.indices.data(), r.indices.size() / 3, true, 0, true,
                              true, enc, error))
        d.fail(r.where + ": --draco-base: " + error);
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
        // Reuse the accessor when nothing else refers to it, so the plain data goes away.
        if (uses[size_t(kv.second)] == 1) {
            m.accessors[size_t(kv.second)] = a;
        } else {
            --uses[size_t(kv.second)];
            m.accessors.push_back(a);
            uses.push_back(1);
            kv.second = int(m.accessors.size() - 1);
        }
    }
    tinygltf::Accessor ia;
    ia.type = TINYGLTF_TYPE_SCALAR;
    ia.count = enc.decoded.indices.size();
    ia.componentType = enc.decoded.point_count <= 65535 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                                        : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    ia.bufferView = -1;
    if (pr.indices >= 0 && uses[size_t(pr.indices)] == 1) {
        m.accessors[size_t(pr.indices)] = ia;
    } else {
        if (pr.indices >= 0) --uses[size_t(pr.indices)];
        m.accessors.push_back(ia);
        uses.push_back(1);
        pr.indices = int(m.accessors.size() - 1);
    }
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
    return enc.point_to_vertex;
}

// Non-POSITION targets (NORMAL, TANGENT) of a --draco-base primitive follow the new order.
void permute_other_targets(Doc& d, Prim& r, const std::vector<uint32_t>& order) {
    tinygltf::Model& m = d.model;
    tinygltf::Primitive& pr = m.meshes[r.mesh].primitives[r.prim];
    for (size_t t = 0; t < pr.targets.size(); ++t)
        for (auto& kv : pr.targets[t]) {
            if (kv.first == "POSITION") continue;
            const tinygltf::Accessor old = m.accessors[size_t(kv.second)];
            int n = type_components(old.type);
            std::vector<double> v = read_accessor(
                d, kv.second, r.where + ".targets[" + std::to_string(t) + "]." + kv.first, -1);
            std::vector<float> p(order.size() * size_t(n));
            for (size_t i = 0; i < order.size(); ++i)
                for (int c = 0; c < n; ++c)
                    p[i * size_t(n) + size_t(c)] = float(v[order[i] * size_t(n) + size_t(c)]);
            tinygltf::Accessor a = old;
            a.count = order.size();
            a.sparse = decltype(a.sparse)();
            a.byteOffset = 0;
            std::vector<double> stored;
            a.bufferView =
                add_pending_view(d, pack_components(p, a.componentType, a.normalized, stored),
                                 TINYGLTF_TARGET_ARRAY_BUFFER);
            set_min_max(a, stored, n);
            m.accessors.push_back(a);
            kv.second = int(m.accessors.size() - 1);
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
            if (uses[size_t(out)] == 1) {
                m.accessors[size_t(out)] = sa;
            } else {
                --uses[size_t(out)];
                m.accessors.push_back(sa);
                uses.push_back(1);
                an.samplers[size_t(ch.sampler)].output = int(m.accessors.size() - 1);
            }
        }
    }
}

// Compresses the targets of every eligible primitive of d in place.
FileReport compress_doc(Doc& d, const EncodeOptions& o) {
    double t0 = double(clock()) / CLOCKS_PER_SEC;
    FileReport rep;
    rep.in_bytes = d.in_bytes;
    std::vector<Prim> prims = morph_prims(d);
    std::vector<int> uses = accessor_uses(d.model);
    // Streams already in the file are passed through, so they are checked as decode would.
    for (const Prim& r : prims)
        if (r.hdmc) {
            std::vector<float> deltas;
            decode_prim_stream(d, r, deltas);
        }
    Progress progress{o};
    size_t candidates = o.auto_structure ? 5 : 1;
    for (const Prim& r : prims)
        if (!r.hdmc && has_position_target(d.model.meshes[r.mesh].primitives[r.prim]))
            progress.total += (r.T + 1) * candidates;

    // Default step per mesh, so that primitives of one mesh meet without cracks.
    std::map<size_t, std::vector<float>> mesh_frames;
    std::vector<std::vector<float>> frames(prims.size());
    for (size_t i = 0; i < prims.size(); ++i) {
        const Prim& r = prims[i];
        if (r.hdmc || !has_position_target(d.model.meshes[r.mesh].primitives[r.prim])) continue;
        frames[i] = read_frames(d, r);
        auto& mf = mesh_frames[r.mesh];
        mf.insert(mf.end(), frames[i].begin(), frames[i].end());
    }
    std::map<size_t, double> mesh_step;
    for (auto& kv : mesh_frames) {
        double diag = diagonal(kv.second);
        mesh_step[kv.first] = o.step > 0 ? o.step : (diag > 0 ? diag / 1000 : 1e-3);
        kv.second.clear();
    }

    double sum_sq = 0;
    size_t samples = 0;
    for (size_t i = 0; i < prims.size(); ++i) {
        Prim& r = prims[i];
        if (frames[i].empty()) continue;
        std::vector<float> original = frames[i]; // input order, for the error
        size_t V_in = r.V;
        std::vector<uint32_t> order;
        if (o.draco_base && !r.draco) {
            order = make_draco_base(d, r, o, uses);
            std::vector<float> f((r.T + 1) * r.V * 3);
            std::copy(r.base.begin(), r.base.end(), f.begin());
            for (size_t t = 1; t <= r.T; ++t)
                for (size_t p = 0; p < r.V; ++p)
                    for (int a = 0; a < 3; ++a)
                        f[(t * r.V + p) * 3 + size_t(a)] =
                            frames[i][(t * V_in + order[p]) * 3 + size_t(a)];
            frames[i] = std::move(f);
            permute_other_targets(d, r, order);
        }
        double step = mesh_step[r.mesh];
        std::vector<float> recon;
        hdmc_structure chosen = HDMC_STRUCTURE_IPP;
        std::vector<uint8_t> stream = encode_frames(frames[i], r.V, r.T + 1, r.indices, step, o,
                                                    progress, recon, chosen, r.where, d.file);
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
        double psq = 0;
        size_t ps = 0;
        for (size_t t = 0; t < r.T; ++t) {
            const float* f = &recon[(t + 1) * r.V * 3];
            for (size_t k = 0; k < r.V * 3; ++k)
                deltas[k] = f[k] - r.base[k];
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
                    double e = shown - double(original[((t + 1) * V_in + src) * 3 + size_t(a)]);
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
        tinygltf::Value::Object ext;
        ext["bufferView"] = tinygltf::Value(add_pending_view(d, std::move(stream), 0));
        d.model.meshes[r.mesh].primitives[r.prim].extensions[kExtensionName] = tinygltf::Value(ext);
        rep.primitives.push_back(pr);
    }
    if (!rep.primitives.empty()) {
        add_unique(d.model.extensionsUsed, kExtensionName);
        if (!o.fallback) add_unique(d.model.extensionsRequired, kExtensionName);
    }
    if (!rep.primitives.empty()) sparsify_weights(d, uses);
    rep.rms = samples ? std::sqrt(sum_sq / double(samples)) : 0;
    rep.seconds = double(clock()) / CLOCKS_PER_SEC - t0;
    return rep;
}

} // namespace

// ------------------------------------------------------------------------------------------------
// Public entry points

Output encode_file(const std::string& in_path, bool glb, const EncodeOptions& options) {
    Doc d = load_doc(in_path, options.limits);
    for (const auto& bv : d.model.bufferViews)
        if (bv.extensions.count("EXT_meshopt_compression") ||
            bv.extensions.count("KHR_meshopt_compression"))
            d.fail("EXT_meshopt_compression is not supported (decompress the file with gltfpack "
                   "first)");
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
        size_t length = prim_stream(d, r, info, &deltas).second;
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
        d.model.meshes[r.mesh].primitives[r.prim].extensions.erase(kExtensionName);
        out.report.primitives.push_back(pr);
    }
    remove_all(d.model.extensionsUsed, kExtensionName);
    remove_all(d.model.extensionsRequired, kExtensionName);
    out.bytes = assemble(d, glb);
    out.report.out_bytes = out.bytes.size();
    return out;
}

FileReport describe_file(const std::string& path, const Limits& limits) {
    Doc d = load_doc(path, limits);
    FileReport rep;
    rep.in_bytes = d.in_bytes;
    for (const Prim& r : morph_prims(d)) {
        PrimitiveReport pr;
        pr.where = r.where;
        pr.vertices = r.V;
        pr.targets = r.T;
        pr.draco_base = r.draco;
        for (int acc : r.target_position)
            pr.raw_bytes += acc >= 0 ? r.V * 12 : 0;
        if (r.hdmc) {
            hdmc_stream_info info;
            size_t length = prim_stream(d, r, info, nullptr).second;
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

MorphDocument load_morph_document(const std::string& path, bool decode_targets,
                                  const Limits& limits) {
    Doc d = load_doc(path, limits);
    MorphDocument out;
    for (const Prim& r : morph_prims(d)) {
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
            auto stream = prim_stream(d, r, info, &mp.targets);
            mp.stream.assign(stream.first, stream.first + stream.second);
            if (!decode_targets) std::vector<float>().swap(mp.targets);
        } else {
            std::vector<float> frames = read_frames(d, r);
            mp.targets.resize(r.T * r.V * 3);
            for (size_t i = 0; i < mp.targets.size(); ++i)
                mp.targets[i] = frames[r.V * 3 + i] - r.base[i % (r.V * 3)];
        }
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

Output build_mesh_cache(const float* positions, size_t V, size_t F, const uint32_t* indices,
                        size_t triangle_count, double fps, const std::vector<std::string>& names,
                        bool glb, const EncodeOptions* options) {
    if (F < 2) throw Error("a mesh cache needs at least 2 frames");
    if (!(fps > 0)) throw Error("fps must be > 0");
    Doc d;
    d.file = "(mesh cache)";
    tinygltf::Model& m = d.model;
    m.asset.version = "2.0";
    m.asset.generator = "hdmc convert";
    size_t T = F - 1, n = V * 3;
    auto add_accessor = [&](int view, int ct, int type, size_t count) {
        tinygltf::Accessor a;
        a.bufferView = view;
        a.componentType = ct;
        a.type = type;
        a.count = count;
        m.accessors.push_back(a);
        return int(m.accessors.size() - 1);
    };
    auto floats = [](const float* p, size_t count) {
        std::vector<uint8_t> b(count * 4);
        std::memcpy(b.data(), p, b.size());
        return b;
    };
    tinygltf::Primitive pr;
    pr.mode = kModeTriangles;
    int pos = add_accessor(add_pending_view(d, floats(positions, n), TINYGLTF_TARGET_ARRAY_BUFFER),
                           TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V);
    set_min_max(m.accessors[size_t(pos)], std::vector<double>(positions, positions + n), 3);
    pr.attributes["POSITION"] = pos;
    {
        bool small = V <= 65535;
        std::vector<uint8_t> b(triangle_count * 3 * (small ? 2 : 4));
        for (size_t i = 0; i < triangle_count * 3; ++i) {
            if (small) {
                uint16_t x = uint16_t(indices[i]);
                std::memcpy(&b[i * 2], &x, 2);
            } else
                std::memcpy(&b[i * 4], &indices[i], 4);
        }
        pr.indices = add_accessor(
            add_pending_view(d, std::move(b), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
            small ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
            TINYGLTF_TYPE_SCALAR, triangle_count * 3);
    }
    std::vector<float> delta(n);
    for (size_t t = 0; t < T; ++t) {
        const float* f = positions + (t + 1) * n;
        for (size_t k = 0; k < n; ++k)
            delta[k] = f[k] - positions[k];
        int a =
            add_accessor(add_pending_view(d, floats(delta.data(), n), TINYGLTF_TARGET_ARRAY_BUFFER),
                         TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V);
        set_min_max(m.accessors[size_t(a)], std::vector<double>(delta.begin(), delta.end()), 3);
        pr.targets.push_back({{"POSITION", a}});
    }
    tinygltf::Mesh mesh;
    mesh.name = "mesh_cache";
    mesh.primitives.push_back(pr);
    mesh.weights.assign(T, 0.0);
    if (!names.empty()) {
        tinygltf::Value::Array arr;
        for (size_t t = 0; t < T; ++t)
            arr.push_back(
                tinygltf::Value(t + 1 < names.size() ? names[t + 1] : std::to_string(t + 1)));
        tinygltf::Value::Object extras;
        extras["targetNames"] = tinygltf::Value(arr);
        mesh.extras = tinygltf::Value(extras);
    }
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.mesh = 0;
    node.name = "mesh_cache";
    m.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    m.scenes.push_back(scene);
    m.defaultScene = 0;

    // Key k shows frame k: all weights 0 at k = 0, else weight k-1 = 1. LINEAR between one-hot
    // keys is exactly linear interpolation of vertex positions between consecutive frames.
    std::vector<float> times(F);
    for (size_t k = 0; k < F; ++k)
        times[k] = float(double(k) / fps);
    int input = add_accessor(add_pending_view(d, floats(times.data(), F), 0),
                             TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, F);
    m.accessors[size_t(input)].minValues = {times.front()};
    m.accessors[size_t(input)].maxValues = {times.back()};
    // The one-hot output is F * T floats of which T are 1: a sparse accessor over zeros.
    std::vector<uint8_t> idx(T * 4), one(T * 4);
    for (size_t k = 1; k < F; ++k) {
        uint32_t at = uint32_t(k * T + (k - 1));
        float v = 1.0f;
        std::memcpy(&idx[(k - 1) * 4], &at, 4);
        std::memcpy(&one[(k - 1) * 4], &v, 4);
    }
    if (F * T > 0xffffffffull) throw Error("too many frames for one weights animation");
    int output = add_accessor(-1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, F * T);
    tinygltf::Accessor& oa = m.accessors[size_t(output)];
    oa.sparse.isSparse = true;
    oa.sparse.count = int(T);
    oa.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    oa.sparse.indices.byteOffset = 0;
    oa.sparse.values.byteOffset = 0;
    int iv = add_pending_view(d, std::move(idx), 0), vv = add_pending_view(d, std::move(one), 0);
    m.accessors[size_t(output)].sparse.indices.bufferView = iv;
    m.accessors[size_t(output)].sparse.values.bufferView = vv;
    tinygltf::Animation anim;
    anim.name = "mesh_cache";
    tinygltf::AnimationSampler s;
    s.input = input;
    s.output = output;
    s.interpolation = "LINEAR";
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel ch;
    ch.sampler = 0;
    ch.target_node = 0;
    ch.target_path = "weights";
    anim.channels.push_back(ch);
    m.animations.push_back(anim);

    Output out;
    out.report.in_bytes = (F * n + triangle_count * 3) * 4;
    if (options)
        out.report = compress_doc(d, *options),
        out.report.in_bytes = (F * n + triangle_count * 3) * 4;
    out.bytes = assemble(d, glb);
    out.report.out_bytes = out.bytes.size();
    return out;
}

void load_base_mesh(const std::string& path, std::vector<float>& positions,
                    std::vector<uint32_t>& indices) {
    Doc d = load_doc(path, Limits());
    std::vector<Prim> prims = morph_prims(d);
    if (!prims.empty()) {
        positions = prims[0].base;
        indices = prims[0].indices;
        return;
    }
    for (size_t m = 0; m < d.model.meshes.size(); ++m)
        for (size_t p = 0; p < d.model.meshes[m].primitives.size(); ++p) {
            const tinygltf::Primitive& pr = d.model.meshes[m].primitives[p];
            if ((pr.mode != -1 && pr.mode != kModeTriangles) || !pr.attributes.count("POSITION"))
                continue;
            Prim r = read_prim(d, m, p);
            positions = r.base;
            indices = r.indices;
            return;
        }
    d.fail("no triangle primitive");
}

} // namespace hdmc::gltf
