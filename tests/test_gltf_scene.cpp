// The rest of a scene (static and skinned meshes, skins, animations) is coded with
// EXT_meshopt_compression at the precisions of ScenePrecision: each checked here against the
// input after `decode`, vertex by vertex and triangle by triangle, since the vertices are
// reordered.

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf_codec.h"
#include "hdmc.h"
#include "test_glb.h"
#include "test_util.h"

using nlohmann::json;
using namespace hdmc;

namespace {

std::string scene_path(const std::string& name) {
    return test_temp_dir("scene") + "/" + name;
}

struct Glb {
    json j;
    std::vector<uint8_t> bin;
};

Glb parse_glb(const std::vector<uint8_t>& b) {
    Glb g;
    g.j = glb_json(b, &g.bin);
    return g;
}

// What decoding a file refuses it with (empty: accepted).
std::string decode_error(const std::string& path) {
    try {
        gltf::decode_file(path, true);
    } catch (const gltf::Error& e) {
        return e.what();
    }
    return "";
}

// A plain (decoded) accessor as doubles, normalized integers scaled as glTF says.
std::vector<double> values(const Glb& g, int index) {
    const json& a = g.j["accessors"][size_t(index)];
    const json& v = g.j["bufferViews"][a["bufferView"].get<size_t>()];
    static const std::map<std::string, int> kComponents = {
        {"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT4", 16}};
    int n = kComponents.at(a["type"]), ct = a["componentType"];
    bool normalized = a.value("normalized", false);
    size_t cs = ct == 5126 || ct == 5125 ? 4 : ct == 5122 || ct == 5123 ? 2 : 1;
    size_t stride = v.value("byteStride", size_t(n) * cs);
    size_t at = v.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
    std::vector<double> out;
    for (size_t i = 0; i < a["count"].get<size_t>(); ++i)
        for (int c = 0; c < n; ++c) {
            const uint8_t* p = &g.bin.at(at + i * stride + size_t(c) * cs);
            double x = 0;
            if (ct == 5126) {
                float f;
                std::memcpy(&f, p, 4);
                x = f;
            } else if (ct == 5125) {
                uint32_t u;
                std::memcpy(&u, p, 4);
                x = u;
            } else if (ct == 5123) {
                uint16_t u;
                std::memcpy(&u, p, 2);
                x = normalized ? u / 65535.0 : u;
            } else if (ct == 5122) {
                int16_t s;
                std::memcpy(&s, p, 2);
                x = normalized ? std::max(s / 32767.0, -1.0) : s;
            } else if (ct == 5121) {
                x = normalized ? *p / 255.0 : *p;
            } else {
                x = normalized ? std::max(int8_t(*p) / 127.0, -1.0) : int8_t(*p);
            }
            out.push_back(x);
        }
    return out;
}

// A static mesh (POSITION, NORMAL, TEXCOORD_0, indices) and a skinned one (JOINTS_0,
// WEIGHTS_0, a skin of two joints), animated by rotation and translation samplers.
struct Scene {
    size_t V = 0;
    std::vector<float> position, normal, uv, weights, ibm, times, rotation, translation;
    std::vector<uint8_t> joints;
    std::vector<uint32_t> indices;
    std::vector<uint8_t> glb;

    Scene() {
        const uint32_t rings = 8, segments = 12;
        V = hdmc_sample_vertex_count(rings, segments);
        position.resize(V * 3);
        indices.resize(hdmc_sample_triangle_count(rings, segments) * 3);
        hdmc_generate_sample(position.data(), indices.data(), rings, segments, 1);
        for (size_t v = 0; v < V; ++v) {
            double a = 0.37 * double(v), b = 0.11 * double(v);
            normal.insert(normal.end(), {float(std::cos(a) * std::sin(b)),
                                         float(std::sin(a) * std::sin(b)), float(std::cos(b))});
            uv.insert(uv.end(),
                      {float(std::fmod(0.013 * double(v), 1.0)), float(0.5 + 0.4 * std::sin(a))});
            joints.insert(joints.end(), {uint8_t(v % 2), uint8_t((v + 1) % 2), 0, 0});
            float w = float(v % 7) / 7;
            weights.insert(weights.end(), {w, 1 - w, 0, 0});
        }
        for (int m = 0; m < 2; ++m)
            for (int i = 0; i < 16; ++i)
                ibm.push_back(i % 5 == 0 ? 1.0f : i == 12 ? -0.25f * float(m) : 0.0f);
        for (int k = 0; k < 30; ++k) {
            double t = k / 30.0, h = 0.5 * 2.1 * t;
            times.push_back(float(t));
            rotation.insert(rotation.end(), {0.0f, float(std::sin(h)), 0.0f, float(std::cos(h))});
            // Small, with a zero component: the exponential filter must not take 0's exponent.
            translation.insert(translation.end(),
                               {0.0f, float(0.002 * std::sin(6 * t)), float(0.001 * (1 + t))});
        }
        std::vector<uint8_t> bin;
        json views = json::array(), accessors = json::array();
        auto accessor = [&](auto data, int ct, size_t count, const char* type, bool normalized,
                            bool bounds = false) {
            size_t at = append(bin, data);
            views.push_back(
                {{"buffer", 0}, {"byteOffset", at}, {"byteLength", data.size() * sizeof(data[0])}});
            json a = {{"bufferView", views.size() - 1},
                      {"componentType", ct},
                      {"count", count},
                      {"type", type}};
            if (normalized) a["normalized"] = true;
            if (bounds) {
                json lo = json::array(), hi = json::array();
                for (int c = 0; c < 3; ++c) {
                    float l = INFINITY, h = -INFINITY;
                    for (size_t i = 0; i < count; ++i)
                        l = std::min(l, float(data[i * 3 + size_t(c)])),
                        h = std::max(h, float(data[i * 3 + size_t(c)]));
                    lo.push_back(l), hi.push_back(h);
                }
                a["min"] = lo, a["max"] = hi;
            }
            if (std::string(type) == "SCALAR" && ct == 5126)
                a["min"] = {data.front()}, a["max"] = {data.back()};
            accessors.push_back(a);
            return accessors.size() - 1;
        };
        size_t pos = accessor(position, 5126, V, "VEC3", false, true);
        size_t nrm = accessor(normal, 5126, V, "VEC3", false);
        size_t tex = accessor(uv, 5126, V, "VEC2", false);
        size_t idx = accessor(indices, 5125, indices.size(), "SCALAR", false);
        // The skinned mesh has its own copies, so that each primitive owns its accessors.
        size_t pos2 = accessor(position, 5126, V, "VEC3", false, true);
        size_t nrm2 = accessor(normal, 5126, V, "VEC3", false);
        size_t jnt = accessor(joints, 5121, V, "VEC4", false);
        size_t wgt = accessor(weights, 5126, V, "VEC4", false);
        size_t idx2 = accessor(indices, 5125, indices.size(), "SCALAR", false);
        size_t mat = accessor(ibm, 5126, 2, "MAT4", false);
        size_t tim = accessor(times, 5126, times.size(), "SCALAR", false);
        size_t rot = accessor(rotation, 5126, times.size(), "VEC4", false);
        size_t trn = accessor(translation, 5126, times.size(), "VEC3", false);
        json j = {
            {"asset", {{"version", "2.0"}}},
            {"scene", 0},
            {"scenes", {{{"nodes", {0, 1, 2}}}}},
            {"nodes",
             {{{"mesh", 0}, {"name", "static"}},
              {{"mesh", 1}, {"skin", 0}},
              {{"name", "root"}, {"children", {3}}},
              {{"name", "tip"}, {"translation", {0.0, 0.25, 0.0}}}}},
            {"skins", {{{"joints", {2, 3}}, {"inverseBindMatrices", mat}}}},
            {"meshes",
             {{{"primitives",
                {{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", tex}}},
                  {"indices", idx}}}}},
              {{"primitives",
                {{{"attributes",
                   {{"POSITION", pos2}, {"NORMAL", nrm2}, {"JOINTS_0", jnt}, {"WEIGHTS_0", wgt}}},
                  {"indices", idx2}}}}}}},
            {"animations",
             {{{"samplers", {{{"input", tim}, {"output", rot}}, {{"input", tim}, {"output", trn}}}},
               {"channels",
                {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}},
                 {{"sampler", 1}, {"target", {{"node", 3}, {"path", "translation"}}}}}}}}},
            {"accessors", accessors},
            {"bufferViews", views},
            {"buffers", {{{"byteLength", bin.size()}}}}};
        glb = make_glb(j, bin);
    }
};

double position_extent(const Scene& s) {
    double extent = 0;
    for (int c = 0; c < 3; ++c) {
        double lo = INFINITY, hi = -INFINITY;
        for (size_t v = 0; v < s.V; ++v)
            lo = std::min(lo, double(s.position[v * 3 + size_t(c)])),
            hi = std::max(hi, double(s.position[v * 3 + size_t(c)]));
        extent = std::max(extent, hi - lo);
    }
    return extent;
}

// Output vertex -> input vertex, by nearest position (the sample's vertices are distinct).
std::vector<size_t> match(const Scene& s, const std::vector<double>& p) {
    std::vector<size_t> to(p.size() / 3);
    for (size_t i = 0; i < to.size(); ++i) {
        double best = INFINITY;
        for (size_t v = 0; v < s.V; ++v) {
            double d = 0;
            for (int c = 0; c < 3; ++c)
                d += std::pow(p[i * 3 + size_t(c)] - s.position[v * 3 + size_t(c)], 2);
            if (d < best) best = d, to[i] = v;
        }
    }
    return to;
}

// Triangles as input vertex triples, each rotated to start at its smallest, sorted.
std::vector<std::array<size_t, 3>> triangles(const std::vector<double>& idx,
                                             const std::vector<size_t>& to) {
    std::vector<std::array<size_t, 3>> t;
    for (size_t i = 0; i + 2 < idx.size(); i += 3) {
        std::array<size_t, 3> c = {to[size_t(idx[i])], to[size_t(idx[i + 1])],
                                   to[size_t(idx[i + 2])]};
        std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
        t.push_back(c);
    }
    std::sort(t.begin(), t.end());
    return t;
}

} // namespace

TEST_CASE("glTF: static and skinned meshes, skins and animations are coded with meshopt at "
          "their stated precisions") {
    Scene s;
    std::string in = scene_path("scene.glb"), out = scene_path("scene.hdmc.glb"),
                plain = scene_path("scene.plain.glb");
    write_bytes(in, s.glb);
    gltf::EncodeOptions o;
    gltf::Output enc = gltf::encode_file(in, true, o);
    write_bytes(out, enc.bytes);
    Glb e = parse_glb(enc.bytes);

    // Every accessor is on a meshopt view but where coding would not pay (a few hundred bytes
    // at most), and the normals' bytes need KHR_mesh_quantization.
    size_t coded = 0;
    for (const json& a : e.j["accessors"]) {
        const json& v = e.j["bufferViews"][a["bufferView"].get<size_t>()];
        bool meshopt =
            v.contains("extensions") && v["extensions"].contains("EXT_meshopt_compression");
        CAPTURE(a.dump());
        CHECK((meshopt || v["byteLength"].get<size_t>() < 512));
        coded += meshopt;
    }
    CHECK(coded >= 9);
    auto required = e.j["extensionsRequired"];
    CHECK(std::find(required.begin(), required.end(), "KHR_mesh_quantization") != required.end());
    // Smaller than the same file with only its morph primitives compressed (here: none).
    gltf::EncodeOptions morph_only = o;
    morph_only.scene = false;
    size_t plain_size = gltf::encode_file(in, true, morph_only).bytes.size();
    MESSAGE("scene coded: " << enc.bytes.size() << " bytes, morph-only: " << plain_size);
    CHECK(enc.bytes.size() * 2 < plain_size);

    gltf::Output dec = gltf::decode_file(out, true);
    Glb g = parse_glb(dec.bytes);
    const gltf::ScenePrecision& p = o.scene_precision;
    const double grid = position_extent(s) / std::ldexp(1.0, p.position_bits);
    for (size_t mesh = 0; mesh < 2; ++mesh) {
        CAPTURE(mesh);
        const json& pr = g.j["meshes"][mesh]["primitives"][0];
        const json& at = pr["attributes"];
        std::vector<double> pos = values(g, at["POSITION"]), nrm = values(g, at["NORMAL"]);
        std::vector<size_t> to = match(s, pos);
        double worst_position = 0, worst_degrees = 0;
        for (size_t i = 0; i < to.size(); ++i) {
            const double* a = &nrm[i * 3];
            const float* b = &s.normal[to[i] * 3];
            double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            double cross = std::hypot(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                                      a[0] * b[1] - a[1] * b[0]);
            worst_degrees = std::max(worst_degrees, std::atan2(cross, dot) * 180 / M_PI);
            for (size_t c = 0; c < 3; ++c)
                worst_position =
                    std::max(worst_position, std::fabs(pos[i * 3 + c] - s.position[to[i] * 3 + c]));
        }
        MESSAGE("mesh " << mesh << ": position error " << worst_position << " (grid " << grid
                        << "), normal " << worst_degrees << " degrees");
        CHECK(worst_position <= grid / 2);
        // 8-bit components err by 0.5/127 each: sqrt(3) * 0.5 / 127 radians, 0.39 degrees.
        CHECK(worst_degrees <= 0.391);
        // The same triangles, however reordered.
        std::vector<double> idx = values(g, pr["indices"]);
        std::vector<double> in_idx(s.indices.begin(), s.indices.end());
        std::vector<size_t> identity(s.V);
        for (size_t v = 0; v < s.V; ++v)
            identity[v] = v;
        CHECK(triangles(idx, to) == triangles(in_idx, identity));
        if (mesh == 0) {
            std::vector<double> uv = values(g, at["TEXCOORD_0"]);
            double worst = 0;
            for (size_t i = 0; i < to.size(); ++i)
                for (size_t c = 0; c < 2; ++c)
                    worst = std::max(worst, std::fabs(uv[i * 2 + c] - s.uv[to[i] * 2 + c]));
            CHECK(worst <= 1.0 / std::ldexp(1.0, p.texcoord_bits) / 2);
        } else {
            std::vector<double> jn = values(g, at["JOINTS_0"]), w = values(g, at["WEIGHTS_0"]);
            for (size_t i = 0; i < to.size(); ++i) {
                double sum = 0;
                for (size_t c = 0; c < 4; ++c) {
                    CHECK(jn[i * 4 + c] == s.joints[to[i] * 4 + c]);
                    CHECK(std::fabs(w[i * 4 + c] - s.weights[to[i] * 4 + c]) <= 1.0 / 255);
                    sum += w[i * 4 + c] * 255;
                }
                CHECK(std::lround(sum) == 255);
            }
        }
    }
    // Inverse bind matrices and key times exactly; rotations and translations within their bits.
    CHECK(values(g, g.j["skins"][0]["inverseBindMatrices"]) ==
          std::vector<double>(s.ibm.begin(), s.ibm.end()));
    const json& an = g.j["animations"][0];
    CHECK(values(g, an["samplers"][0]["input"]) ==
          std::vector<double>(s.times.begin(), s.times.end()));
    std::vector<double> rot = values(g, an["samplers"][0]["output"]),
                        trn = values(g, an["samplers"][1]["output"]);
    double worst_rot = 0, worst_trn = 0;
    for (size_t k = 0; k < s.times.size(); ++k) {
        double plus = 0, minus = 0; // q and -q are one rotation
        for (size_t c = 0; c < 4; ++c)
            plus = std::max(plus, std::fabs(rot[k * 4 + c] - s.rotation[k * 4 + c])),
            minus = std::max(minus, std::fabs(rot[k * 4 + c] + s.rotation[k * 4 + c]));
        worst_rot = std::max(worst_rot, std::min(plus, minus));
        for (size_t c = 0; c < 3; ++c) {
            double x = s.translation[k * 3 + c];
            int e = 0;
            std::frexp(
                std::max({std::fabs(s.translation[k * 3]), std::fabs(s.translation[k * 3 + 1]),
                          std::fabs(s.translation[k * 3 + 2])}),
                &e);
            worst_trn = std::max(worst_trn, std::fabs(trn[k * 3 + c] - x) /
                                                std::ldexp(1.0, e - p.vector_bits + 1));
        }
    }
    MESSAGE("rotation error " << worst_rot << " per component, translation error " << worst_trn
                              << " steps of the exponential filter");
    // Within 2^(1 - bits), the half step when a component is exactly +-1, and within one step
    // of gltfpack's 12-bit quaternions (three components in +-1/sqrt(2) on a signed 12-bit grid).
    CHECK(worst_rot <= std::ldexp(1.0, 1 - p.rotation_bits));
    CHECK(worst_rot <= std::sqrt(0.5) / std::ldexp(1.0, 11));
    CHECK(worst_trn <= 0.5);
}

TEST_CASE("glTF: --morph-only and --no-meshopt leave the rest of the scene plain") {
    Scene s;
    std::string in = scene_path("plain-rest.glb");
    write_bytes(in, s.glb);
    for (int variant = 0; variant < 2; ++variant) {
        gltf::EncodeOptions o;
        (variant ? o.meshopt_attributes : o.scene) = false;
        Glb e = parse_glb(gltf::encode_file(in, true, o).bytes);
        for (const json& v : e.j["bufferViews"])
            CHECK(!v.contains("extensions"));
        CHECK(!e.j.contains("extensionsRequired"));
    }
}

TEST_CASE("glTF: a real character keeps its structure through the whole-scene encode") {
    std::string in = std::string(HDMC_SHARED_DIR) + "/data/gltf/RobotExpressive.glb";
    if (!std::ifstream(in)) {
        MESSAGE("skipped: " << in << " is absent (needs ../shared)");
        return;
    }
    std::vector<uint8_t> original = read_bytes(in);
    Glb a = parse_glb(original);
    gltf::Output enc = gltf::encode_file(in, true, gltf::EncodeOptions());
    std::string out = scene_path("robot.glb");
    write_bytes(out, enc.bytes);
    Glb b = parse_glb(gltf::decode_file(out, true).bytes);
    MESSAGE("RobotExpressive: " << original.size() << " -> " << enc.bytes.size() << " bytes");
    CHECK(enc.bytes.size() * 2 < original.size());
    for (const char* list : {"meshes", "nodes", "skins", "animations", "materials", "images"})
        CHECK(a.j[list].size() == b.j[list].size());
    for (size_t m = 0; m < a.j["meshes"].size(); ++m) {
        const json &pa = a.j["meshes"][m]["primitives"], &pb = b.j["meshes"][m]["primitives"];
        REQUIRE(pa.size() == pb.size());
        for (size_t p = 0; p < pa.size(); ++p) {
            CHECK(pa[p]["attributes"].size() == pb[p]["attributes"].size());
            CHECK(pa[p].value("targets", json::array()).size() ==
                  pb[p].value("targets", json::array()).size());
        }
    }
    for (size_t i = 0; i < a.j["animations"].size(); ++i)
        CHECK(a.j["animations"][i]["channels"].size() == b.j["animations"][i]["channels"].size());
}

TEST_CASE("glTF: an empty EXT_meshopt_compression fallback buffer (as glTF Transform writes one "
          "when it compressed nothing) is read; another empty buffer is refused") {
    Scene s;
    std::string in = scene_path("empty-fallback.in.glb");
    write_bytes(in, s.glb);
    Glb g = parse_glb(s.glb);
    for (int fallback = 0; fallback < 2; ++fallback) {
        CAPTURE(fallback);
        json j = g.j;
        json b = {{"byteLength", 0}};
        if (fallback) b["extensions"]["EXT_meshopt_compression"]["fallback"] = true;
        j["buffers"].push_back(b);
        j["extensionsUsed"] = {"EXT_meshopt_compression"};
        std::string path = scene_path(fallback ? "empty-fallback.glb" : "empty-buffer.glb");
        write_bytes(path, make_glb(j, g.bin));
        std::string error = decode_error(path);
        if (fallback)
            CHECK(error.empty());
        else
            CHECK(error.find("buffers[1].byteLength") != std::string::npos);
    }
}

TEST_CASE("glTF: a blend-shape base is no coarser than the scene's position grid; "
          "--coarse-base takes it from the stream") {
    const uint32_t rings = 10, segments = 14, F = 6;
    size_t V = hdmc_sample_vertex_count(rings, segments);
    std::vector<float> frames(V * 3 * F);
    std::vector<uint32_t> indices(hdmc_sample_triangle_count(rings, segments) * 3);
    hdmc_generate_sample(frames.data(), indices.data(), rings, segments, F);
    gltf::Output plain = gltf::build_mesh_cache(frames.data(), V, F, indices.data(),
                                                indices.size() / 3, 30, {}, true, nullptr);
    std::string in = scene_path("shapes.glb");
    write_bytes(in, plain.bytes);
    double extent = 0;
    for (int c = 0; c < 3; ++c) {
        double lo = INFINITY, hi = -INFINITY;
        for (size_t v = 0; v < V; ++v)
            lo = std::min(lo, double(frames[v * 3 + size_t(c)])),
            hi = std::max(hi, double(frames[v * 3 + size_t(c)]));
        extent = std::max(extent, hi - lo);
    }
    for (bool fine : {true, false}) {
        CAPTURE(fine);
        gltf::EncodeOptions o;
        o.fine_base = fine;
        gltf::Output enc = gltf::encode_file(in, true, o);
        REQUIRE(enc.report.primitives.size() == 1);
        CHECK(enc.report.primitives[0].stream_base == !fine);
        std::string out = scene_path(fine ? "shapes.fine.glb" : "shapes.coarse.glb");
        write_bytes(out, enc.bytes);
        gltf::MorphDocument doc = gltf::load_morph_document(out);
        REQUIRE(doc.primitives.size() == 1);
        const gltf::MorphPrimitive& p = doc.primitives[0];
        REQUIRE(p.vertex_count == V);
        // Vertices may be reordered: each base vertex against its nearest input vertex.
        double worst = 0;
        for (size_t i = 0; i < V; ++i) {
            double best = INFINITY;
            for (size_t v = 0; v < V; ++v) {
                double d = 0;
                for (size_t c = 0; c < 3; ++c)
                    d = std::max(d, std::fabs(double(p.base[i * 3 + c]) - frames[v * 3 + c]));
                best = std::min(best, d);
            }
            worst = std::max(worst, best);
        }
        double grid = extent / std::ldexp(1.0, o.scene_precision.position_bits);
        MESSAGE(std::string(fine ? "fine" : "coarse")
                << " base: largest error " << worst << ", grid " << grid << ", step "
                << enc.report.primitives[0].step);
        if (fine)
            CHECK(worst <= grid / 2);
        else
            CHECK(worst > grid / 2); // the stream's step is far coarser than the grid
        // A base of its own: the stream codes the targets relative to it ("delta"), and what a
        // decoder shows (base + target) is what the encoder measured, vertex for vertex.
        Glb g = parse_glb(enc.bytes);
        const json& ext =
            g.j["meshes"][0]["primitives"][0]["extensions"]["EXT_hdmc_morph_compression"];
        CHECK(ext.value("delta", false) == fine);
        CHECK(ext.value("base", false) == !fine);
        double shown_max = 0;
        for (size_t i = 0; i < V; ++i) {
            size_t j = 0;
            double best = INFINITY;
            for (size_t v = 0; v < V; ++v) {
                double d = 0;
                for (size_t c = 0; c < 3; ++c)
                    d += std::pow(double(p.base[i * 3 + c]) - frames[v * 3 + c], 2);
                if (d < best) best = d, j = v;
            }
            for (size_t t = 0; t + 1 < F; ++t) {
                double e2 = 0;
                for (size_t c = 0; c < 3; ++c) {
                    double shown =
                        double(float(p.base[i * 3 + c] + p.targets[(t * V + i) * 3 + c]));
                    e2 += std::pow(shown - frames[((t + 1) * V + j) * 3 + c], 2);
                }
                shown_max = std::max(shown_max, std::sqrt(e2));
            }
        }
        CHECK(std::fabs(shown_max - enc.report.primitives[0].max_error) <=
              1e-6 * enc.report.primitives[0].max_error);
    }
    // "delta" is a boolean and excludes "base".
    Glb g = parse_glb(gltf::encode_file(in, true, gltf::EncodeOptions()).bytes);
    for (const json& bad : {json{{"delta", 1}}, json{{"base", true}}}) {
        json j = g.j;
        j["meshes"][0]["primitives"][0]["extensions"]["EXT_hdmc_morph_compression"].update(bad);
        std::string path = scene_path("bad-delta.glb");
        write_bytes(path, make_glb(j, g.bin));
        std::string error = decode_error(path);
        CAPTURE(error);
        CHECK((error.find("delta: not a boolean") != std::string::npos ||
               error.find("base and delta are exclusive") != std::string::npos));
    }
}
