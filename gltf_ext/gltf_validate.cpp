// Structural checks of an untrusted glTF document (gltf_validate.h).
//
// Only what this layer relies on is checked, following the glTF 2.0 specification's rules for
// those properties: a file that passes the Khronos validator passes here.

#include "gltf_validate.h"

#include "files.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace hdmc::gltf::detail {

int json_depth(const char* text, size_t size, int limit) {
    int depth = 0, deepest = 0;
    bool in_string = false;
    for (size_t i = 0; i < size; ++i) {
        char c = text[i];
        if (in_string) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > deepest && (deepest = depth) > limit) return deepest;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return deepest;
}

namespace {

using json = nlohmann::json;

struct Bad {
    std::string what;
};

[[noreturn]] void bad(const std::string& what) {
    throw Bad{what};
}

// A member name from the file as a message shows it: as is when it looks like an identifier,
// else quoted (escaped, cut short), so a crafted key can neither forge a line nor fill a screen.
std::string shown_key(const std::string& key) {
    bool plain = !key.empty() && key.size() <= 64;
    for (char c : key)
        plain = plain && (std::isalnum((unsigned char)c) || c == '_');
    return plain ? key : hdmc::files::quoted(key, 40);
}

std::string at(const std::string& where, const char* key) {
    return where + "." + shown_key(key);
}

std::string item(const std::string& array, size_t i) {
    return array + "[" + std::to_string(i) + "]";
}

std::string human_bytes(double b) { // binary units, as --max-memory takes them
    char s[32];
    if (b >= 1024.0 * 1024 * 1024)
        std::snprintf(s, sizeof s, "%.1f GiB", b / (1024.0 * 1024 * 1024));
    else
        std::snprintf(s, sizeof s, "%.1f MiB", b / (1024.0 * 1024));
    return s;
}

// An integer member (glTF writes indices and counts as integers; 3.0 is taken as 3).
bool integer(const json& v, int64_t* out) {
    if (v.is_number_unsigned()) {
        uint64_t u = v.get<uint64_t>();
        if (u > uint64_t(INT64_MAX)) return false;
        *out = int64_t(u);
        return true;
    }
    if (v.is_number_integer()) {
        *out = v.get<int64_t>();
        return true;
    }
    if (v.is_number_float()) {
        double d = v.get<double>();
        if (!(d >= -9007199254740992.0 && d <= 9007199254740992.0) || d != double(int64_t(d)))
            return false;
        *out = int64_t(d);
        return true;
    }
    return false;
}

struct Checker {
    const json& doc;
    size_t max_memory;
    bool glb;
    std::vector<int64_t> buffer_length, view_length, view_stride, accessor_count;
    std::vector<size_t> mesh_targets; // morph targets of each mesh (of all its primitives)

    size_t size_of(const char* array) const {
        auto it = doc.find(array);
        return it != doc.end() && it->is_array() ? it->size() : 0;
    }

    // The value of an optional integer member in [lo, hi]; fallback when absent.
    int64_t number(const json& o, const char* key, const std::string& where, int64_t lo, int64_t hi,
                   int64_t fallback, bool required = false) const {
        auto it = o.find(key);
        if (it == o.end()) {
            if (required) bad(at(where, key) + ": missing");
            return fallback;
        }
        int64_t v = 0;
        if (!integer(*it, &v)) bad(at(where, key) + ": not an integer");
        if (v < lo || v > hi)
            bad(at(where, key) + ": " + std::to_string(v) + " not in [" + std::to_string(lo) +
                ", " + std::to_string(hi) + "]");
        return v;
    }

    // An index into a top-level array; -1 when absent and not required.
    int64_t index(const json& o, const char* key, const char* array, const std::string& where,
                  bool required = false) const {
        std::string one = array; // "accessors" -> "accessor", "meshes" -> "mesh"
        one.erase(one.size() - (one.compare(one.size() - 4, 4, "shes") == 0 ? 2 : 1));
        return index_value(o, key, one.c_str(), size_of(array), where, required);
    }

    int64_t index_value(const json& o, const char* key, const char* what, size_t count,
                        const std::string& where, bool required) const {
        auto it = o.find(key);
        if (it == o.end()) {
            if (required) bad(at(where, key) + ": missing");
            return -1;
        }
        return check_index(*it, what, count, at(where, key));
    }

    static int64_t check_index(const json& v, const char* what, size_t count,
                               const std::string& where) {
        int64_t i = 0;
        if (!integer(v, &i)) bad(where + ": not an integer index");
        if (i < 0 || uint64_t(i) >= count)
            bad(where + ": " + what + " " + std::to_string(i) + " out of range (the file has " +
                std::to_string(count) + ")");
        return i;
    }

    // A member that must be an object / array when present.
    const json* object(const json& o, const char* key, const std::string& where,
                       bool required = false) const {
        auto it = o.find(key);
        if (it == o.end()) {
            if (required) bad(at(where, key) + ": missing");
            return nullptr;
        }
        if (!it->is_object()) bad(at(where, key) + ": not an object");
        return &*it;
    }
    const json* array(const json& o, const char* key, const std::string& where,
                      bool required = false) const {
        auto it = o.find(key);
        if (it == o.end()) {
            if (required) bad(at(where, key) + ": missing");
            return nullptr;
        }
        if (!it->is_array()) bad(at(where, key) + ": not an array");
        return &*it;
    }

    void top_level() const {
        for (const char* name :
             {"accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials",
              "meshes", "nodes", "samplers", "scenes", "skins", "textures"}) {
            const json* a = array(doc, name, "");
            if (!a) continue;
            for (size_t i = 0; i < a->size(); ++i)
                if (!(*a)[i].is_object()) bad(item(name, i) + ": not an object");
        }
        for (const char* name : {"extensionsUsed", "extensionsRequired"})
            if (const json* a = array(doc, name, ""))
                for (size_t i = 0; i < a->size(); ++i)
                    if (!(*a)[i].is_string()) bad(item(name, i) + ": not a string");
        if (doc.contains("extensions") && !doc["extensions"].is_object())
            bad("extensions: not an object");
        std::vector<std::string> used;
        if (const json* u = array(doc, "extensionsUsed", ""))
            for (const json& e : *u)
                used.push_back(e.get<std::string>());
        if (const json* r = array(doc, "extensionsRequired", ""))
            for (size_t i = 0; i < r->size(); ++i)
                if (std::find(used.begin(), used.end(), (*r)[i].get<std::string>()) == used.end())
                    bad(item("extensionsRequired", i) + ": " +
                        shown_key((*r)[i].get<std::string>()) +
                        " is not in extensionsUsed");
        declared_extensions(doc, "", used);
        index(doc, "scene", "scenes", "");
    }

    // Every extension object anywhere must be declared in extensionsUsed (a loader decides from
    // that list whether it can read the file).
    static void declared_extensions(const json& o, const std::string& w,
                                    const std::vector<std::string>& used) {
        if (o.is_object()) {
            for (auto it = o.begin(); it != o.end(); ++it) {
                if (it.key() == "extensions" && it->is_object())
                    for (auto e = it->begin(); e != it->end(); ++e)
                        if (std::find(used.begin(), used.end(), e.key()) == used.end())
                            bad(w + ".extensions." + shown_key(e.key()) +
                                ": not declared in extensionsUsed");
                if (it.key() != "extras")
                    declared_extensions(*it,
                                        w.empty() ? shown_key(it.key())
                                                  : w + "." + shown_key(it.key()),
                                        used);
            }
        } else if (o.is_array()) {
            for (size_t i = 0; i < o.size(); ++i)
                if (o[i].is_object() || o[i].is_array())
                    declared_extensions(o[i], item(w, i), used);
        }
    }

    void buffers() {
        for (size_t b = 0; b < size_of("buffers"); ++b) {
            const json& o = doc["buffers"][b];
            std::string w = item("buffers", b);
            // An EXT_meshopt_compression fallback holds no bytes: glTF Transform writes one of
            // byteLength 0 when it compressed nothing (its schema minimum is 1; no view can read
            // it either way).
            const int64_t least = is_meshopt_fallback_buffer(o) && !o.contains("uri") ? 0 : 1;
            buffer_length.push_back(number(o, "byteLength", w, least, INT64_MAX, 0, true));
            if (o.contains("uri") && !o["uri"].is_string()) bad(w + ".uri: not a string");
            // Without a uri a buffer's bytes are a GLB's BIN chunk, which only buffers[0] can be
            // (glTF 2.0 4.4.3.3), or come from an extension: of those only EXT_meshopt_compression
            // fallbacks are known here, buffers no view reads plainly. tinygltf would give every
            // other one a copy of the BIN chunk (2 500 of them in a 460 KB file: 1 GB), or fail on
            // a .gltf, in its own words.
            if (!o.contains("uri") && !is_meshopt_fallback_buffer(o) && !(glb && b == 0))
                bad(w + ".uri: missing (" +
                    (glb ? "only buffers[0] can be the GLB's BIN chunk"
                         : "a .gltf file has no BIN chunk") +
                    ", and it is no EXT_meshopt_compression fallback)");
        }
        for (size_t v = 0; v < size_of("bufferViews"); ++v) {
            const json& o = doc["bufferViews"][v];
            std::string w = item("bufferViews", v);
            int64_t b = index(o, "buffer", "buffers", w, true);
            int64_t offset = number(o, "byteOffset", w, 0, INT64_MAX, 0);
            int64_t length = number(o, "byteLength", w, 1, INT64_MAX, 0, true);
            if (offset > buffer_length[size_t(b)] || length > buffer_length[size_t(b)] - offset)
                bad(w + ": bytes " + std::to_string(offset) + " .. " +
                    std::to_string(offset + length) + " run past buffers[" + std::to_string(b) +
                    "] (" + std::to_string(buffer_length[size_t(b)]) + " bytes)");
            view_length.push_back(length);
            view_stride.push_back(number(o, "byteStride", w, 4, 252, 0));
        }
    }

    static int components(const std::string& type) {
        if (type == "SCALAR") return 1;
        if (type == "VEC2") return 2;
        if (type == "VEC3") return 3;
        if (type == "VEC4" || type == "MAT2") return 4;
        if (type == "MAT3") return 9;
        if (type == "MAT4") return 16;
        return 0;
    }
    static int component_bytes(int64_t ct) {
        switch (ct) {
        case 5120:
        case 5121:
            return 1;
        case 5122:
        case 5123:
            return 2;
        case 5125:
        case 5126:
            return 4;
        }
        return 0;
    }

    // count elements of elem bytes at stride from offset fit in bufferView view.
    void fits(int64_t view, int64_t offset, int64_t count, int64_t elem, int64_t stride,
              const std::string& w) const {
        int64_t length = view_length[size_t(view)];
        // count <= 2^32 and stride <= 252 keep every product far below 2^63.
        if (offset > length || (count - 1) * stride + elem > length - offset)
            bad(w + ": " + std::to_string(count) + " elements of " + std::to_string(elem) +
                " bytes from byte " + std::to_string(offset) + " do not fit in bufferViews[" +
                std::to_string(view) + "] (" + std::to_string(length) + " bytes)");
    }

    void accessors() {
        for (size_t a = 0; a < size_of("accessors"); ++a) {
            const json& o = doc["accessors"][a];
            std::string w = item("accessors", a);
            int64_t ct = number(o, "componentType", w, 0, INT64_MAX, 0, true);
            int cs = component_bytes(ct);
            if (cs == 0) bad(w + ".componentType: " + std::to_string(ct) + " is not a glTF type");
            if (!o.contains("type") || !o["type"].is_string()) bad(w + ".type: missing");
            int n = components(o["type"].get<std::string>());
            if (n == 0) bad(w + ".type: " + o["type"].get<std::string>() + " is not a glTF type");
            int64_t count = number(o, "count", w, 1, int64_t(1) << 32, 0, true);
            accessor_count.push_back(count);
            int64_t elem = int64_t(cs) * n;
            int64_t view = index(o, "bufferView", "bufferViews", w);
            int64_t offset = number(o, "byteOffset", w, 0, INT64_MAX, 0);
            if (view >= 0) {
                int64_t stride = view_stride[size_t(view)] ? view_stride[size_t(view)] : elem;
                if (stride < elem)
                    bad(w + ": bufferViews[" + std::to_string(view) + "].byteStride " +
                        std::to_string(stride) + " is smaller than an element (" +
                        std::to_string(elem) + " bytes)");
                fits(view, offset, count, elem, stride, w);
            } else if (double(count) * n * sizeof(double) > double(max_memory) && max_memory) {
                // Without a bufferView the accessor is zeros (plus sparse values): nothing in the
                // file bounds its size, so the budget does.
                bad(w + ": " + std::to_string(count) + " elements without a bufferView need " +
                    human_bytes(double(count) * n * 8) + ", over the memory budget of " +
                    human_bytes(double(max_memory)));
            }
            const json* sparse = object(o, "sparse", w);
            if (!sparse) continue;
            std::string sw = w + ".sparse";
            int64_t sc = number(*sparse, "count", sw, 1, count, 0, true);
            const json* ind = object(*sparse, "indices", sw, true);
            const json* val = object(*sparse, "values", sw, true);
            int64_t iv = index(*ind, "bufferView", "bufferViews", sw + ".indices", true);
            int64_t ict = number(*ind, "componentType", sw + ".indices", 0, INT64_MAX, 0, true);
            if (ict != 5121 && ict != 5123 && ict != 5125)
                bad(sw + ".indices.componentType: " + std::to_string(ict) +
                    " is not an unsigned integer type");
            int64_t ioff = number(*ind, "byteOffset", sw + ".indices", 0, INT64_MAX, 0);
            fits(iv, ioff, sc, component_bytes(ict), component_bytes(ict), sw + ".indices");
            int64_t vv = index(*val, "bufferView", "bufferViews", sw + ".values", true);
            int64_t voff = number(*val, "byteOffset", sw + ".values", 0, INT64_MAX, 0);
            fits(vv, voff, sc, elem, elem, sw + ".values");
        }
    }

    void images_textures_materials() const {
        for (size_t i = 0; i < size_of("images"); ++i) {
            const json& o = doc["images"][i];
            std::string w = item("images", i);
            index(o, "bufferView", "bufferViews", w);
            for (const char* key : {"uri", "mimeType"})
                if (o.contains(key) && !o[key].is_string()) bad(at(w, key) + ": not a string");
        }
        for (size_t t = 0; t < size_of("textures"); ++t) {
            const json& o = doc["textures"][t];
            std::string w = item("textures", t);
            index(o, "source", "images", w);
            index(o, "sampler", "samplers", w);
        }
        for (size_t m = 0; m < size_of("materials"); ++m)
            texture_refs(doc["materials"][m], item("materials", m));
    }

    // Every texture reference in a material, core or extension: an object member named
    // "...Texture" whose "index" names a texture.
    void texture_refs(const json& o, const std::string& w) const {
        if (o.is_object()) {
            for (auto it = o.begin(); it != o.end(); ++it) {
                const std::string& k = it.key();
                std::string kw = w + "." + k;
                bool texture_info = k.size() >= 7 && k.compare(k.size() - 7, 7, "Texture") == 0;
                if (texture_info) {
                    if (!it->is_object()) bad(kw + ": not an object");
                    index(*it, "index", "textures", kw, true);
                }
                texture_refs(*it, kw);
            }
        } else if (o.is_array()) {
            for (size_t i = 0; i < o.size(); ++i)
                texture_refs(o[i], item(w, i));
        }
    }

    // Accessor indices of an attribute map; every one must have the given count (-1: the first).
    int64_t attribute_map(const json& map, const std::string& w, int64_t count) const {
        if (!map.is_object()) bad(w + ": not an object");
        for (auto it = map.begin(); it != map.end(); ++it) {
            std::string aw = at(w, it.key().c_str());
            int64_t a = check_index(*it, "accessor", accessor_count.size(), aw);
            if (count < 0) count = accessor_count[size_t(a)];
            if (accessor_count[size_t(a)] != count)
                bad(aw + ": accessor " + std::to_string(a) + " has " +
                    std::to_string(accessor_count[size_t(a)]) + " vertices, the base has " +
                    std::to_string(count));
        }
        return count;
    }

    // Default weights, of a mesh or a node: one number per morph target of the mesh (glTF 2.0
    // 3.7.2.2 and 5.25; the Khronos validator's MESH_INVALID_WEIGHTS_COUNT and
    // NODE_WEIGHTS_INVALID errors). Refused, not repaired: nothing tells which weights are
    // missing or extra, and players disagree on what they show.
    void weights(const json& o, const std::string& w, size_t targets) const {
        const json* wt = array(o, "weights", w);
        if (!wt) return;
        for (size_t i = 0; i < wt->size(); ++i)
            if (!(*wt)[i].is_number()) bad(item(w + ".weights", i) + ": not a number");
        if (wt->size() != targets)
            bad(w + ".weights: " + std::to_string(wt->size()) + " weights for " +
                std::to_string(targets) + " morph targets");
    }

    void meshes() {
        double claimed = 0; // bytes of frames the morph primitives decode to
        for (size_t m = 0; m < size_of("meshes"); ++m) {
            const json& mesh = doc["meshes"][m];
            std::string mw = item("meshes", m);
            const json* prims = array(mesh, "primitives", mw, true);
            if (prims->empty()) bad(mw + ".primitives: empty");
            size_t mesh_T = 0;
            for (size_t p = 0; p < prims->size(); ++p) {
                const json& prim = (*prims)[p];
                std::string pw = item(mw + ".primitives", p);
                if (!prim.is_object()) bad(pw + ": not an object");
                const json* attrs = object(prim, "attributes", pw, true);
                int64_t V = -1;
                if (attrs->contains("POSITION"))
                    V = accessor_count[size_t(check_index((*attrs)["POSITION"], "accessor",
                                                          accessor_count.size(),
                                                          pw + ".attributes.POSITION"))];
                V = attribute_map(*attrs, pw + ".attributes", V);
                int64_t ind = index(prim, "indices", "accessors", pw);
                if (ind >= 0) {
                    const json& ia = doc["accessors"][size_t(ind)];
                    int64_t ct = ia.value("componentType", int64_t(0));
                    if (ia.value("type", std::string()) != "SCALAR" ||
                        (ct != 5121 && ct != 5123 && ct != 5125))
                        bad(pw + ".indices: accessor " + std::to_string(ind) +
                            " is not a SCALAR of unsigned integers");
                }
                index(prim, "material", "materials", pw);
                number(prim, "mode", pw, 0, 6, 4);
                const json* targets = array(prim, "targets", pw);
                size_t T = targets ? targets->size() : 0;
                // glTF 2.0 3.7.2.2: every primitive of a mesh has the same number of targets
                // (the validator's MESH_PRIMITIVES_UNEQUAL_TARGETS_COUNT). Refused, not
                // repaired: the mesh's weights drive target i of every primitive together, and
                // no count is the right one to cut or pad the others to.
                if (p == 0) mesh_T = T;
                if (T != mesh_T)
                    bad(pw + ".targets: " + std::to_string(T) + " morph targets, " + mw +
                        ".primitives[0] has " + std::to_string(mesh_T) +
                        " (all primitives of a mesh have the same number)");
                for (size_t t = 0; t < T; ++t) {
                    // glTF 2.0 schema: a morph target has at least one attribute (tinygltf
                    // would write an empty one as null).
                    const json& target = (*targets)[t];
                    std::string tw = item(pw + ".targets", t);
                    if (target.is_object() && target.empty())
                        bad(tw + ": a morph target without attributes");
                    attribute_map(target, tw, V);
                    // A target displaces an attribute of the base (glTF 2.0 3.7.2.2; the
                    // validator's MESH_PRIMITIVE_MORPH_TARGET_NO_BASE_ACCESSOR): a NORMAL delta
                    // without base normals has nothing to apply to, and its stream (the
                    // extension's attributes.NORMAL) no frame 0. Refused, not repaired by
                    // dropping the target: the input is invalid as it stands, and which of the
                    // two the author got wrong is not ours to guess.
                    for (auto it = target.begin(); it != target.end(); ++it)
                        if (!attrs->contains(it.key()))
                            bad(at(tw, it.key().c_str()) + ": the primitive has no " +
                                shown_key(it.key()) + " attribute for this target to displace");
                }
                if (const json* ext = object(prim, "extensions", pw)) {
                    std::string ew = pw + ".extensions";
                    if (const json* h = object(*ext, "EXT_hdmc_morph_compression", ew))
                        hdmc_extension(*h, ew + ".EXT_hdmc_morph_compression");
                    if (const json* d = object(*ext, "KHR_draco_mesh_compression", ew)) {
                        std::string dw = ew + ".KHR_draco_mesh_compression";
                        index(*d, "bufferView", "bufferViews", dw, true);
                        const json* da = object(*d, "attributes", dw, true);
                        for (auto it = da->begin(); it != da->end(); ++it)
                            number(*da, it.key().c_str(), dw + ".attributes", 0, INT32_MAX, 0);
                    }
                }
                // Converting holds a few copies of every frame of a morph primitive.
                double bytes = double(T + 1) * double(V > 0 ? V : 0) * 12 * 4;
                claimed += bytes;
                if (max_memory && claimed > double(max_memory))
                    bad(pw + ": " + std::to_string(T) + " morph targets of " + std::to_string(V) +
                        " vertices need about " + human_bytes(claimed) +
                        " in all, over the memory budget of " + human_bytes(double(max_memory)));
            }
            weights(mesh, mw, mesh_T);
            mesh_targets.push_back(mesh_T);
        }
    }

    // Every member of the extension object with the type its schema and README give it
    // (EXT_hdmc_morph_compression/schema): tinygltf drops a null member, so "base": null would
    // otherwise read as an absent one, false.
    void hdmc_extension(const json& h, const std::string& hw) const {
        index(h, "bufferView", "bufferViews", hw, true);
        if (h.contains("base") && !h["base"].is_boolean()) bad(hw + ".base: not a boolean");
        if (h.contains("delta") && !h["delta"].is_boolean()) bad(hw + ".delta: not a boolean");
        if (h.value("base", false) == true && h.value("delta", false) == true)
            bad(hw + ": base and delta are exclusive (a delta stream codes no base)");
        if (const json* a = object(h, "attributes", hw))
            for (auto it = a->begin(); it != a->end(); ++it) {
                if (it.key() != "NORMAL" && it.key() != "TANGENT")
                    bad(at(hw + ".attributes", it.key().c_str()) +
                        ": only NORMAL and TANGENT streams are defined");
                index(*a, it.key().c_str(), "bufferViews", hw + ".attributes");
            }
        object(h, "extensions", hw);
    }

    void nodes() const {
        size_t N = size_of("nodes");
        std::vector<int64_t> parent(N, -1);
        for (size_t n = 0; n < N; ++n) {
            const json& o = doc["nodes"][n];
            std::string w = item("nodes", n);
            int64_t mesh = index(o, "mesh", "meshes", w);
            if (o.contains("weights") && mesh < 0)
                bad(w + ".weights: the node has no mesh (glTF 2.0 5.25: weights need one)");
            if (mesh >= 0) weights(o, w, mesh_targets[size_t(mesh)]);
            index(o, "skin", "skins", w);
            index(o, "camera", "cameras", w);
            if (const json* ch = array(o, "children", w))
                for (size_t c = 0; c < ch->size(); ++c) {
                    int64_t k = check_index((*ch)[c], "node", N, item(w + ".children", c));
                    if (parent[size_t(k)] >= 0 || size_t(k) == n)
                        bad(item(w + ".children", c) + ": node " + std::to_string(k) +
                            " already has a parent (the node hierarchy must be a forest)");
                    parent[size_t(k)] = int64_t(n);
                }
            if (const json* ext = object(o, "extensions", w))
                if (const json* inst = object(*ext, "EXT_mesh_gpu_instancing", w + ".extensions"))
                    if (const json* at =
                            object(*inst, "attributes", w + ".extensions.EXT_mesh_gpu_instancing"))
                        attribute_map(*at, w + ".extensions.EXT_mesh_gpu_instancing.attributes",
                                      -1);
        }
        // With one parent each, a cycle is a walk up that comes back: colour the walks.
        std::vector<uint8_t> state(N, 0); // 0 unseen, 1 on the current walk, 2 known to end
        for (size_t n = 0; n < N; ++n) {
            size_t k = n;
            bool loop = false;
            for (;;) {
                if (state[k] != 0) {
                    loop = state[k] == 1;
                    break;
                }
                state[k] = 1;
                if (parent[k] < 0) break;
                k = size_t(parent[k]);
            }
            for (size_t j = n; state[j] == 1; j = size_t(parent[j])) {
                state[j] = 2;
                if (parent[j] < 0) break;
            }
            if (loop) bad(item("nodes", k) + ": the node hierarchy has a cycle");
        }
        for (size_t s = 0; s < size_of("scenes"); ++s) {
            std::string w = item("scenes", s);
            if (const json* ns = array(doc["scenes"][s], "nodes", w))
                for (size_t i = 0; i < ns->size(); ++i)
                    check_index((*ns)[i], "node", N, item(w + ".nodes", i));
        }
        for (size_t s = 0; s < size_of("skins"); ++s) {
            const json& o = doc["skins"][s];
            std::string w = item("skins", s);
            index(o, "inverseBindMatrices", "accessors", w);
            index(o, "skeleton", "nodes", w);
            const json* joints = array(o, "joints", w, true);
            for (size_t j = 0; j < joints->size(); ++j)
                check_index((*joints)[j], "node", N, item(w + ".joints", j));
        }
    }

    void animations() const {
        for (size_t a = 0; a < size_of("animations"); ++a) {
            const json& o = doc["animations"][a];
            std::string w = item("animations", a);
            const json* samplers = array(o, "samplers", w, true);
            for (size_t s = 0; s < samplers->size(); ++s) {
                std::string sw = item(w + ".samplers", s);
                const json& so = (*samplers)[s];
                if (!so.is_object()) bad(sw + ": not an object");
                int64_t in = index(so, "input", "accessors", sw, true);
                index(so, "output", "accessors", sw, true);
                const json& ia = doc["accessors"][size_t(in)];
                if (ia.value("type", std::string()) != "SCALAR" ||
                    ia.value("componentType", int64_t(0)) != 5126)
                    bad(sw + ".input: accessor " + std::to_string(in) +
                        " is not a SCALAR of floats (key times)");
                if (so.contains("interpolation") && !so["interpolation"].is_string())
                    bad(sw + ".interpolation: not a string");
            }
            const json* channels = array(o, "channels", w, true);
            for (size_t c = 0; c < channels->size(); ++c) {
                std::string cw = item(w + ".channels", c);
                const json& co = (*channels)[c];
                if (!co.is_object()) bad(cw + ": not an object");
                index_value(co, "sampler", "sampler", samplers->size(), cw, true);
                const json* target = object(co, "target", cw, true);
                // Optional in glTF (KHR_animation_pointer targets no node), but tinygltf drops
                // the whole animation then: refused rather than lost.
                if (!target->contains("node"))
                    bad(cw + ".target.node: missing (channels that animate no node, as with "
                             "KHR_animation_pointer, are not supported)");
                index(*target, "node", "nodes", cw + ".target");
                if (!target->contains("path") || !(*target)["path"].is_string())
                    bad(cw + ".target.path: missing or not a string");
                // The output's type follows the path (glTF 2.0, 5.22.2).
                std::string path = (*target)["path"].get<std::string>();
                const char* want = path == "weights"       ? "SCALAR"
                                   : path == "rotation"    ? "VEC4"
                                   : path == "translation" ? "VEC3"
                                   : path == "scale"       ? "VEC3"
                                                           : nullptr;
                int64_t s = co.value("sampler", int64_t(0));
                int64_t out = (*samplers)[size_t(s)].value("output", int64_t(-1));
                if (want && doc["accessors"][size_t(out)].value("type", std::string()) != want)
                    bad(cw + ": a " + path + " channel needs a " + want + " output, accessor " +
                        std::to_string(out) + " is not");
            }
        }
    }
};

} // namespace

bool is_meshopt_fallback_buffer(const nlohmann::json& b) {
    const char* const name = "EXT_meshopt_compression";
    if (!b.is_object() || !b.contains("extensions") || !b["extensions"].is_object()) return false;
    const nlohmann::json& e = b["extensions"];
    if (!e.contains(name) || !e[name].is_object()) return false;
    const nlohmann::json& x = e[name];
    return x.contains("fallback") && x["fallback"].is_boolean() && x["fallback"].get<bool>();
}

std::string validate_document(const nlohmann::json& doc, size_t max_memory, bool glb) {
    Checker c{doc, max_memory, glb, {}, {}, {}, {}, {}};
    try {
        c.top_level();
        c.buffers();
        c.accessors();
        c.images_textures_materials();
        c.meshes();
        c.nodes();
        c.animations();
    } catch (const Bad& b) {
        return b.what;
    }
    return std::string();
}

} // namespace hdmc::gltf::detail
