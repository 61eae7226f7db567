// The output's JSON text, as short as glTF allows: members equal to the schema's default are
// left out and numbers are written with the fewest digits that read back as the same float32.
// Accessor data and bounds are float32, so they keep their values exactly; a transform given
// with more digits moves by at most half a float32 ulp (6e-8 relative), which no runtime
// shows. A character's JSON is about half its file otherwise.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "gltf_doc.h"

namespace hdmc::gltf::detail {

namespace {

bool is_array_of(const nlohmann::json& v, std::initializer_list<double> values) {
    if (!v.is_array() || v.size() != values.size()) return false;
    size_t i = 0;
    for (double x : values)
        if (!v[i].is_number() || v[i++].get<double>() != x) return false;
    return true;
}

// Removes o[key] when it holds the default (compared as numbers, strings or booleans).
void drop_default(nlohmann::json& o, const char* key, const nlohmann::json& fallback) {
    auto it = o.find(key);
    if (it == o.end()) return;
    bool same = it->is_number() && fallback.is_number()
                    ? it->get<double>() == fallback.get<double>()
                    : *it == fallback;
    if (same) o.erase(it);
}

template <class F> void each(nlohmann::json& j, const char* list, F f) {
    auto it = j.find(list);
    if (it == j.end() || !it->is_array()) return;
    for (nlohmann::json& o : *it)
        if (o.is_object()) f(o);
}

void drop_defaults(nlohmann::json& j) {
    each(j, "nodes", [](nlohmann::json& n) {
        if (n.contains("translation") && is_array_of(n["translation"], {0, 0, 0}))
            n.erase("translation");
        if (n.contains("rotation") && is_array_of(n["rotation"], {0, 0, 0, 1})) n.erase("rotation");
        if (n.contains("scale") && is_array_of(n["scale"], {1, 1, 1})) n.erase("scale");
    });
    each(j, "animations", [](nlohmann::json& a) {
        each(a, "samplers", [](nlohmann::json& s) { drop_default(s, "interpolation", "LINEAR"); });
    });
    each(j, "accessors", [](nlohmann::json& a) {
        drop_default(a, "byteOffset", 0);
        drop_default(a, "normalized", false);
    });
    each(j, "bufferViews", [](nlohmann::json& v) { drop_default(v, "byteOffset", 0); });
    each(j, "meshes", [](nlohmann::json& m) {
        each(m, "primitives", [](nlohmann::json& p) { drop_default(p, "mode", 4); });
    });
}

// The shortest decimal that reads back as v rounded to float32 (integers exactly).
void put_number(std::string& out, double v) {
    char buf[32];
    if (std::nearbyint(v) == v && std::fabs(v) < 1e15) {
        std::snprintf(buf, sizeof buf, "%.0f", v);
        out += buf;
        return;
    }
    float f = float(v);
    if (!std::isfinite(f)) { // past float32's range: every digit a double has
        std::snprintf(buf, sizeof buf, "%.17g", v);
        out += buf;
        return;
    }
    for (int digits = 1; digits <= 9; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, v);
        if (std::strtof(buf, nullptr) == f) break;
    }
    out += buf;
}

void put(std::string& out, const nlohmann::json& v, bool verbatim) {
    switch (v.type()) {
    case nlohmann::json::value_t::object: {
        out += '{';
        bool first = true;
        for (auto it = v.begin(); it != v.end(); ++it) {
            if (!first) out += ',';
            first = false;
            out += nlohmann::json(it.key()).dump();
            out += ':';
            // Extras are the author's: their numbers keep every digit.
            put(out, it.value(), verbatim || it.key() == "extras");
        }
        out += '}';
        break;
    }
    case nlohmann::json::value_t::array: {
        out += '[';
        for (size_t i = 0; i < v.size(); ++i) {
            if (i) out += ',';
            put(out, v[i], verbatim);
        }
        out += ']';
        break;
    }
    case nlohmann::json::value_t::number_float:
        if (!verbatim) {
            put_number(out, v.get<double>());
            break;
        }
        [[fallthrough]];
    default:
        out += v.dump();
    }
}

} // namespace

std::string compact_json(nlohmann::json& j) {
    drop_defaults(j);
    std::string out;
    put(out, j, false);
    return out;
}

} // namespace hdmc::gltf::detail
