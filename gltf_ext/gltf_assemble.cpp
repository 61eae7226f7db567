// Output assembly: the document rebuilt into one buffer that holds exactly the bufferViews still
// in use (so removed target data really goes away, while every other bufferView keeps its bytes
// and its alignment modulo 4), serialised with the input's extras put back.

#include "gltf_doc.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <ostream>
#include <streambuf>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

namespace hdmc::gltf::detail {

// Output assembly

namespace {

// A stream buffer that writes into a byte vector (reserved for the file's buffer): the output is
// serialised once, not into a string and then copied.
struct Bytes : std::streambuf {
    std::vector<uint8_t> bytes;
    explicit Bytes(size_t expected) { bytes.reserve(expected + (size_t(1) << 16)); }
    int_type overflow(int_type c) override {
        if (c != traits_type::eof()) bytes.push_back(uint8_t(c));
        return traits_type::not_eof(c);
    }
    std::streamsize xsputn(const char* p, std::streamsize n) override {
        bytes.insert(bytes.end(), p, p + n);
        return n;
    }
};

// Calls f(int&) on every accessor reference this layer knows; f may renumber them.
template <class F> void for_each_accessor_ref(tinygltf::Model& m, F f) {
    auto ref = [&](int& a) {
        if (a >= 0) f(a);
    };
    for (auto& mesh : m.meshes)
        for (auto& pr : mesh.primitives) {
            ref(pr.indices);
            for (auto& kv : pr.attributes)
                ref(kv.second);
            for (auto& t : pr.targets)
                for (auto& kv : t)
                    ref(kv.second);
        }
    for (auto& s : m.skins)
        ref(s.inverseBindMatrices);
    for (auto& an : m.animations)
        for (auto& s : an.samplers)
            ref(s.input), ref(s.output);
    for (auto& n : m.nodes) {
        auto it = n.extensions.find("EXT_mesh_gpu_instancing");
        if (it == n.extensions.end() || !it->second.IsObject() ||
            !it->second.Get("attributes").IsObject())
            continue;
        tinygltf::Value::Object ext = it->second.Get<tinygltf::Value::Object>();
        tinygltf::Value::Object at = ext["attributes"].Get<tinygltf::Value::Object>();
        bool moved = false;
        for (auto& kv : at) {
            if (!kv.second.IsNumber()) continue;
            int a = int(kv.second.GetNumberAsDouble()), b = a;
            ref(b);
            if (b != a) kv.second = tinygltf::Value(b), moved = true;
        }
        if (!moved) continue;
        ext["attributes"] = tinygltf::Value(std::move(at));
        it->second = tinygltf::Value(std::move(ext));
    }
}

bool same_layout(const tinygltf::Accessor& a, const tinygltf::Accessor& b) {
    return a.componentType == b.componentType && a.normalized == b.normalized && a.type == b.type &&
           a.count == b.count && a.minValues.size() == b.minValues.size() &&
           a.maxValues.size() == b.maxValues.size();
}

} // namespace

std::vector<int> accessor_uses(const tinygltf::Model& m) {
    std::vector<int> uses(m.accessors.size(), 0);
    // Counting renumbers nothing, so the model is not modified.
    for_each_accessor_ref(const_cast<tinygltf::Model&>(m), [&](int& a) {
        if (size_t(a) < uses.size()) ++uses[size_t(a)];
    });
    return uses;
}

bool accessor_refs_known(const tinygltf::Model& m) {
    for (const std::string& e : m.extensionsUsed) {
        bool known =
            e.rfind("KHR_materials_", 0) == 0 || e == kExtensionName || e == kDracoExtension ||
            e == "EXT_mesh_gpu_instancing" || e == "KHR_mesh_quantization" ||
            e == "KHR_texture_transform" || e == "KHR_texture_basisu" || e == "EXT_texture_webp" ||
            e == "EXT_texture_avif" || e == "KHR_lights_punctual" || e == "KHR_xmp_json_ld";
        if (!known) return false;
    }
    return true;
}

std::vector<int> share_target_accessors(Doc& d, Prim& r, const std::string& attribute,
                                        std::vector<int>& uses) {
    tinygltf::Model& m = d.model;
    auto& targets = m.meshes[r.mesh].primitives[r.prim].targets;
    std::vector<int> own;
    for (const auto& t : targets) {
        auto it = t.find(attribute);
        if (it == t.end()) continue;
        int a = it->second;
        if (a < 0 || size_t(a) >= m.accessors.size() || uses[size_t(a)] != 1) return {};
        const tinygltf::Accessor& acc = m.accessors[size_t(a)];
        // Only accessors that are nothing but the extension's placeholders: no data, and no
        // name or extras a user could miss.
        if (acc.bufferView >= 0 || acc.sparse.isSparse || !acc.name.empty() ||
            acc.extras.Type() != tinygltf::NULL_TYPE || !acc.extensions.empty())
            return {};
        own.push_back(a);
    }
    if (own.size() < 2) return {};
    tinygltf::Accessor& shared = m.accessors[size_t(own[0])];
    for (int a : own)
        if (!same_layout(m.accessors[size_t(a)], shared)) return {};
    for (size_t i = 1; i < own.size(); ++i) {
        const tinygltf::Accessor& a = m.accessors[size_t(own[i])];
        for (size_t c = 0; c < shared.minValues.size(); ++c)
            shared.minValues[c] = std::min(shared.minValues[c], a.minValues[c]);
        for (size_t c = 0; c < shared.maxValues.size(); ++c)
            shared.maxValues[c] = std::max(shared.maxValues[c], a.maxValues[c]);
        uses[size_t(own[i])] = 0;
    }
    for (auto& t : targets) {
        auto it = t.find(attribute);
        if (it != t.end()) it->second = own[0];
    }
    uses[size_t(own[0])] = int(own.size());
    if (attribute == "POSITION")
        for (int& a : r.target_position)
            if (a >= 0) a = own[0];
    return std::vector<int>(own.begin() + 1, own.end());
}

void remove_accessors(Doc& d, std::vector<int> dead) {
    tinygltf::Model& m = d.model;
    std::vector<int> uses = accessor_uses(m);
    std::vector<bool> drop(m.accessors.size(), false);
    for (int a : dead) {
        // Callers hand over what they freed; something still referred to is kept, not broken.
        assert(a >= 0 && size_t(a) < m.accessors.size());
        if (uses[size_t(a)] == 0) drop[size_t(a)] = true;
    }
    std::vector<int> remap(m.accessors.size(), -1);
    std::vector<tinygltf::Accessor> kept;
    nlohmann::json* original = d.original.is_object() && d.original.contains("accessors") &&
                                       d.original["accessors"].is_array()
                                   ? &d.original["accessors"]
                                   : nullptr;
    for (size_t i = 0; i < m.accessors.size(); ++i) {
        if (drop[i]) continue;
        remap[i] = int(kept.size());
        kept.push_back(std::move(m.accessors[i]));
    }
    // restore_extras matches the input's JSON to the output by index: drop the same entries.
    if (original)
        for (size_t i = std::min(drop.size(), original->size()); i-- > 0;)
            if (drop[i]) original->erase(i);
    m.accessors = std::move(kept);
    for_each_accessor_ref(m, [&](int& a) {
        assert(size_t(a) < remap.size() && remap[size_t(a)] >= 0);
        a = remap[size_t(a)];
    });
}

// The bufferViews a primitive's Draco and HDMC extensions name (HDMC: the POSITION stream and
// the streams of its `attributes`).
std::vector<int> extension_views(const tinygltf::Primitive& pr) {
    std::vector<int> views;
    auto number = [&](const tinygltf::Value& v, const char* key) {
        if (v.IsObject() && v.Has(key) && v.Get(key).IsNumber())
            views.push_back(int(v.Get(key).GetNumberAsDouble()));
    };
    for (const char* name : {kDracoExtension, kExtensionName}) {
        auto it = pr.extensions.find(name);
        if (it == pr.extensions.end()) continue;
        number(it->second, "bufferView");
        if (std::strcmp(name, kExtensionName) == 0 && it->second.IsObject() &&
            it->second.Has("attributes")) {
            const tinygltf::Value& at = it->second.Get("attributes");
            if (at.IsObject())
                for (const std::string& k : at.Keys())
                    number(at, k.c_str());
        }
    }
    return views;
}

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
    for (const auto& mesh : m.meshes)
        for (const auto& pr : mesh.primitives)
            for (int v : extension_views(pr))
                mark(v);
}

// Rewrites the bufferView members of an extension object (and of its `attributes` when those
// name bufferViews: in EXT_hdmc_morph_compression, not in Draco's, where they are Draco ids).
void remap_ext_view(tinygltf::Value& v, const std::vector<int>& remap, bool attribute_views) {
    if (!v.IsObject()) return;
    tinygltf::Value::Object o = v.Get<tinygltf::Value::Object>();
    auto moved = [&](tinygltf::Value& member) {
        if (!member.IsNumber()) return;
        int old = int(member.GetNumberAsDouble());
        member = tinygltf::Value(old >= 0 && size_t(old) < remap.size() ? remap[size_t(old)] : -1);
    };
    if (o.count("bufferView")) moved(o["bufferView"]);
    if (attribute_views && o.count("attributes") && o["attributes"].IsObject()) {
        tinygltf::Value::Object at = o["attributes"].Get<tinygltf::Value::Object>();
        for (auto& kv : at)
            moved(kv.second);
        o["attributes"] = tinygltf::Value(std::move(at));
    }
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
            for (int v : extension_views(pr))
                mark_other(v);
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
    // The output's buffer, tinygltf's copy of it while it serialises, the file serialised, then
    // (to restore what tinygltf drops) the file rebuilt: three copies at once at most, while the
    // pending views the buffer is made of go as they are copied.
    check_budget(d, 3.0 * double(data_bytes(d)), "writing the output");
    std::vector<bool> used;
    mark_views(d, used);
    std::vector<int> remap(m.bufferViews.size(), -1);
    std::vector<tinygltf::BufferView> views;
    std::vector<uint8_t> data;
    {
        size_t total = 0, length = 0;
        for (size_t v = 0; v < m.bufferViews.size(); ++v)
            if (used[v] && view_bytes(d, int(v), "bufferViews[" + std::to_string(v) + "]", &length))
                total += length + 4;
        data.reserve(total); // not grown by doubling past the budget's count
    }
    std::vector<MeshoptWritten> meshopt_written;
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
        auto mo = d.meshopt.find(int(v));
        // A re-coded input view must still hold what it decoded to (count x stride bytes).
        if (mo != d.meshopt.end() && mo->second.input.empty() &&
            length != mo->second.count * mo->second.stride)
            mo = d.meshopt.end();
        if (mo != d.meshopt.end()) {
            bv.byteLength = append_meshopt_view(mo->second, bytes, data);
            meshopt_written.push_back(MeshoptWritten{int(views.size()), bv.byteLength,
                                                     mo->second.count, mo->second.stride,
                                                     mo->second.filter, mo->second.mode});
        } else {
            data.insert(data.end(), bytes, bytes + length);
        }
        d.pending.erase(int(v)); // copied: it is not held twice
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
                if (it != pr.extensions.end())
                    remap_ext_view(it->second, remap, std::strcmp(name, kExtensionName) == 0);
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
    d.meshopt.clear();

    tinygltf::TinyGLTF writer;
    writer.SetImageWriter(keep_image_uri, nullptr);
    Bytes out(m.buffers.empty() ? 0 : m.buffers[0].data.size());
    {
        std::ostream os(&out);
        if (!writer.WriteGltfSceneToStream(&m, os, !glb, glb))
            throw Error(d.file + ": cannot serialise the output");
    }
    std::vector<uint8_t> s = std::move(out.bytes);
    const size_t buffer_size = m.buffers.empty() ? 0 : m.buffers[0].data.size();
    m.buffers.clear(); // s holds them now
    if (d.original.is_null() && meshopt_written.empty()) return s;

    // tinygltf drops some extras (empty objects inside them, for one); objects keep their
    // indices except bufferViews and buffers, so the input's extras are put back verbatim.
    nlohmann::json j;
    const uint8_t* bin = nullptr;
    size_t bin_size = 0;
    if (glb) {
        const uint8_t* p = s.data();
        size_t json_len = le32(p + 12);
        j = nlohmann::json::parse(s.begin() + 20, s.begin() + long(20 + json_len));
        if (s.size() >= 20 + json_len + 8) {
            // Without tinygltf's padding: make_glb pads it again.
            bin = p + 28 + json_len;
            bin_size =
                std::min({size_t(le32(p + 20 + json_len)), s.size() - 28 - json_len, buffer_size});
        }
    } else {
        j = nlohmann::json::parse(s.begin(), s.end());
    }
    describe_meshopt_views(j, meshopt_written);
    for (auto it = d.original.begin(); !d.original.is_null() && it != d.original.end(); ++it) {
        if (it.key() == "bufferViews" || it.key() == "buffers") continue;
        if (it.key() == "extras")
            j["extras"] = it.value();
        else if (j.contains(it.key()))
            restore_extras(it.value(), j[it.key()]);
    }
    // tinygltf writes an object with no members (a scene or node of only unknown members, which
    // glTF allows) as null, which is not glTF: put the empty object back.
    for (auto it = j.begin(); it != j.end(); ++it)
        if (it->is_array())
            for (auto& element : *it)
                if (element.is_null()) element = nlohmann::json::object();
    if (glb) return make_glb(compact_json(j), bin, bin_size);
    std::string text = j.dump(2);
    return std::vector<uint8_t>(text.begin(), text.end());
}

} // namespace hdmc::gltf::detail
