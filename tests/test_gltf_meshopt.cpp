// A primitive with attributes besides POSITION (issue 16, "nothing stored twice"): its stream
// supplies the positions and triangles, EXT_meshopt_compression codes the other attributes, and
// a reader refuses every malformed EXT_meshopt_compression view.

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf_codec.h"
#include "hdmc.h"
#include "test_glb.h"
#include "test_util.h"

using nlohmann::json;
using namespace hdmc;

namespace {

std::string temp_path(const std::string& name) {
    return test_temp_dir("meshopt") + "/" + name;
}

// The built-in sample (rings x segments, 5 frames) as a primitive with NORMAL, TEXCOORD_0,
// COLOR_0 (normalized bytes), JOINTS_0 and WEIGHTS_0 besides POSITION, and 4 POSITION targets.
struct Skinned {
    size_t V = 0;
    std::vector<float> frames, normal, uv, weights;
    std::vector<uint8_t> color, joints;
    std::vector<int16_t> offsets; // a custom signed attribute, _OFFSET

    std::vector<uint32_t> indices;
    std::vector<uint8_t> glb;
    // indexed false: one vertex per triangle corner and no indices accessor.
    explicit Skinned(bool indexed = true) {
        // Large enough for meshopt to pay (a few hundred bytes saved are not worth a decoder).
        const uint32_t rings = 14, segments = 20, F = 5;
        V = hdmc_sample_vertex_count(rings, segments);
        frames.resize(V * 3 * F);
        indices.resize(hdmc_sample_triangle_count(rings, segments) * 3);
        hdmc_generate_sample(frames.data(), indices.data(), rings, segments, F);
        if (!indexed) {
            std::vector<float> corners(indices.size() * 3 * F);
            for (size_t f = 0; f < F; ++f)
                for (size_t i = 0; i < indices.size(); ++i)
                    for (size_t a = 0; a < 3; ++a)
                        corners[(f * indices.size() + i) * 3 + a] =
                            frames[(f * V + indices[i]) * 3 + a];
            frames = std::move(corners);
            V = indices.size();
            for (uint32_t i = 0; i < V; ++i)
                indices[i] = i;
        }
        for (size_t v = 0; v < V; ++v) {
            double a = 0.37 * double(v), b = 0.11 * double(v);
            normal.insert(normal.end(), {float(std::cos(a) * std::sin(b)),
                                         float(std::sin(a) * std::sin(b)), float(std::cos(b))});
            uv.insert(uv.end(),
                      {float(std::fmod(0.013 * double(v), 1.0)), float(0.5 + 0.4 * std::sin(a))});
            color.insert(color.end(), {uint8_t(v * 7), uint8_t(v * 13), uint8_t(255 - v), 255});
            joints.insert(joints.end(), {uint8_t(v % 3), uint8_t((v + 1) % 3), 0, 0});
            offsets.insert(offsets.end(), {int16_t(-int(v) * 97), int16_t(v * 31 - 1000)});
            float w = float(v % 10) / 10;
            weights.insert(weights.end(), {w, 1 - w, 0, 0});
        }
        std::vector<uint8_t> bin;
        json views = json::array(), accessors = json::array(), targets = json::array();
        auto view = [&](auto data) {
            append(bin, data);
            size_t bytes = data.size() * sizeof(data[0]);
            views.push_back(
                {{"buffer", 0}, {"byteOffset", bin.size() - bytes}, {"byteLength", bytes}});
            return views.size() - 1;
        };
        auto accessor = [&](size_t v, int ct, size_t count, const char* type, bool normalized) {
            json a = {{"bufferView", v}, {"componentType", ct}, {"count", count}, {"type", type}};
            if (normalized) a["normalized"] = true;
            accessors.push_back(a);
            return accessors.size() - 1;
        };
        auto position = [&](const float* p) {
            std::vector<float> v(p, p + V * 3);
            float lo[3] = {v[0], v[1], v[2]}, hi[3] = {v[0], v[1], v[2]};
            for (size_t i = 0; i < v.size(); ++i)
                lo[i % 3] = std::min(lo[i % 3], v[i]), hi[i % 3] = std::max(hi[i % 3], v[i]);
            size_t a = accessor(view(v), 5126, V, "VEC3", false);
            accessors[a]["min"] = {lo[0], lo[1], lo[2]};
            accessors[a]["max"] = {hi[0], hi[1], hi[2]};
            return a;
        };
        json attributes = {{"POSITION", position(frames.data())},
                           {"NORMAL", accessor(view(normal), 5126, V, "VEC3", false)},
                           {"TEXCOORD_0", accessor(view(uv), 5126, V, "VEC2", false)},
                           {"COLOR_0", accessor(view(color), 5121, V, "VEC4", true)},
                           {"JOINTS_0", accessor(view(joints), 5121, V, "VEC4", false)},
                           {"_OFFSET", accessor(view(offsets), 5122, V, "VEC2", false)},
                           {"WEIGHTS_0", accessor(view(weights), 5126, V, "VEC4", false)}};
        size_t idx = accessor(view(indices), 5125, indices.size(), "SCALAR", false);
        for (size_t f = 1; f < F; ++f) {
            std::vector<float> delta(V * 3);
            for (size_t i = 0; i < V * 3; ++i)
                delta[i] = frames[f * V * 3 + i] - frames[i];
            targets.push_back({{"POSITION", position(delta.data())}});
        }
        json primitive = {{"attributes", attributes}, {"mode", 4}, {"targets", targets}};
        if (indexed) primitive["indices"] = idx;
        json j = {{"asset", {{"version", "2.0"}}},
                  {"scenes", {{{"nodes", {0}}}}},
                  {"nodes", {{{"mesh", 0}}}},
                  {"meshes", {{{"primitives", {primitive}}}}},
                  {"accessors", accessors},
                  {"bufferViews", views},
                  {"buffers", {{{"byteLength", bin.size()}}}}};
        glb = make_glb(j, bin);
    }
};

// The built-in sample, 3 rings x 5 segments, as a mesh-cache input.
struct Sample {
    size_t V;
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    explicit Sample(size_t frames)
        : V(hdmc_sample_vertex_count(3, 5)), pos(V * 3 * frames),
          idx(hdmc_sample_triangle_count(3, 5) * 3) {
        hdmc_generate_sample(pos.data(), idx.data(), 3, 5, uint32_t(frames));
    }
};

// An accessor of a plain (decoded) GLB as floats, normalized integers scaled to [0, 1] (or
// [-1, 1]).
std::vector<float> read_floats(const json& j, const std::vector<uint8_t>& bin, size_t index) {
    const json& a = j["accessors"][index];
    const json& bv = j["bufferViews"][a["bufferView"].get<size_t>()];
    size_t n = a["type"] == "SCALAR" ? 1 : a["type"] == "VEC2" ? 2 : a["type"] == "VEC3" ? 3 : 4;
    int ct = a["componentType"];
    size_t cs = ct == 5126 || ct == 5125 ? 4 : ct == 5123 || ct == 5122 ? 2 : 1;
    size_t stride = bv.value("byteStride", n * cs),
           at = bv.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
    std::vector<float> out;
    for (size_t i = 0; i < a["count"].get<size_t>(); ++i)
        for (size_t c = 0; c < n; ++c) {
            const uint8_t* p = &bin[at + i * stride + c * cs];
            float x = 0;
            if (ct == 5126)
                std::memcpy(&x, p, 4);
            else if (ct == 5120)
                x = a.value("normalized", false) ? std::max(float(int8_t(*p)) / 127, -1.0f)
                                                 : float(int8_t(*p));
            else if (cs == 1)
                x = a.value("normalized", false) ? float(*p) / 255 : float(*p);
            else if (ct == 5122) {
                int16_t s;
                std::memcpy(&s, p, 2);
                x = float(s);
            } else {
                uint16_t s;
                std::memcpy(&s, p, 2);
                x = a.value("normalized", false) ? float(s) / 65535 : float(s);
            }
            out.push_back(x);
        }
    return out;
}

// Triangles as a sorted list, each rotated to start at its smallest index (orientation kept).
std::vector<std::array<uint32_t, 3>> triangle_set(const std::vector<uint32_t>& idx) {
    std::vector<std::array<uint32_t, 3>> t;
    for (size_t i = 0; i + 2 < idx.size(); i += 3) {
        std::array<uint32_t, 3> a = {idx[i], idx[i + 1], idx[i + 2]};
        std::rotate(a.begin(), std::min_element(a.begin(), a.end()), a.end());
        t.push_back(a);
    }
    std::sort(t.begin(), t.end());
    return t;
}

std::string refusal(const std::string& path) {
    std::vector<std::string> messages;
    for (int entry = 0; entry < 4; ++entry) {
        try {
            if (entry == 0) gltf::encode_file(path, true, gltf::EncodeOptions());
            if (entry == 1) gltf::decode_file(path, true);
            if (entry == 2) gltf::describe_file(path);
            if (entry == 3) gltf::load_morph_document(path, false);
            messages.push_back("");
        } catch (const gltf::Error& e) {
            messages.push_back(e.what());
        }
    }
    for (const std::string& m : messages)
        if (m != messages[0]) return "entry points disagree: " + messages[0] + " / " + m;
    return messages[0];
}

} // namespace

TEST_CASE("glTF: a primitive with other attributes takes its base from its stream and codes "
          "them with EXT_meshopt_compression") {
    Skinned s;
    std::string in = temp_path("skinned.glb");
    write_bytes(in, s.glb);
    gltf::EncodeOptions o;
    o.step = 0.002;
    o.fine_base = false; // the stream's base at its step (--coarse-base)
    for (bool glb : {true, false}) {
        CAPTURE(glb);
        gltf::Output out = gltf::encode_file(in, glb, o);
        REQUIRE(out.report.primitives.size() == 1);
        CHECK(out.report.primitives[0].stream_base);
        CHECK_FALSE(out.report.primitives[0].draco_base);
        std::string path = temp_path(glb ? "skinned.hdmc.glb" : "skinned.hdmc.gltf");
        write_bytes(path, out.bytes);
        json j = glb ? glb_json(out.bytes)
                     : json::parse(std::string(out.bytes.begin(), out.bytes.end()));
        const json& prim = j["meshes"][0]["primitives"][0];
        // Nothing is stored twice: no Draco, positions and triangles only in the stream.
        CHECK_FALSE(prim["extensions"].contains("KHR_draco_mesh_compression"));
        CHECK(prim["extensions"][gltf::kExtensionName].value("base", false));
        CHECK_FALSE(
            j["accessors"][prim["attributes"]["POSITION"].get<size_t>()].contains("bufferView"));
        CHECK_FALSE(j["accessors"][prim["indices"].get<size_t>()].contains("bufferView"));
        for (const char* name :
             {"NORMAL", "TEXCOORD_0", "COLOR_0", "JOINTS_0", "WEIGHTS_0", "_OFFSET"}) {
            CAPTURE(name);
            const json& a = j["accessors"][prim["attributes"][name].get<size_t>()];
            const json& bv = j["bufferViews"][a["bufferView"].get<size_t>()];
            REQUIRE(bv["extensions"].contains("EXT_meshopt_compression"));
            const json& e = bv["extensions"]["EXT_meshopt_compression"];
            CHECK(e["mode"] == "ATTRIBUTES");
            CHECK(a["count"] == s.V);
            CHECK(e["count"].get<size_t>() % s.V == 0); // views of one layout are shared
            CHECK(e["byteLength"].get<size_t>() < bv["byteLength"].get<size_t>());
            CHECK(j["buffers"][bv["buffer"].get<size_t>()]["extensions"]["EXT_meshopt_compression"]
                   ["fallback"] == true);
        }
        auto required = j["extensionsRequired"].get<std::vector<std::string>>();
        CHECK(std::count(required.begin(), required.end(), "EXT_meshopt_compression") == 1);

        // The viewer's reader plays it within the step.
        gltf::MorphDocument d = gltf::load_morph_document(path);
        REQUIRE(d.primitives.size() == 1);
        const gltf::MorphPrimitive& p = d.primitives[0];
        REQUIRE(p.vertex_count == s.V);
        CHECK(triangle_set(p.indices) == triangle_set(s.indices)); // in the stream's order
        double worst = 0;
        for (size_t f = 0; f < 5; ++f)
            for (size_t i = 0; i < s.V * 3; ++i) {
                double shown = p.base[i] + (f ? p.targets[(f - 1) * s.V * 3 + i] : 0.0f);
                worst = std::max(worst, std::fabs(shown - s.frames[f * s.V * 3 + i]));
            }
        CHECK(worst <= (0.5 + o.codec.deadzone) * o.step * std::sqrt(2.0) + 1e-6);

        // Encoding the output again passes its meshopt views through byte for byte, filter and
        // all.
        gltf::Output again = gltf::encode_file(path, true, o);
        std::string again_path = temp_path("skinned.again.glb");
        write_bytes(again_path, again.bytes);
        std::vector<uint8_t> bin_first, bin_again;
        json ja = glb_json(again.bytes, &bin_again);
        auto normal_view = [](const json& j, const std::vector<uint8_t>& bin, json* ext) {
            size_t nv = j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"]
                                           .get<size_t>()]["bufferView"];
            REQUIRE(j["bufferViews"][nv]["extensions"].contains("EXT_meshopt_compression"));
            *ext = j["bufferViews"][nv]["extensions"]["EXT_meshopt_compression"];
            size_t at = ext->value("byteOffset", size_t(0)), n = (*ext)["byteLength"];
            REQUIRE(at + n <= bin.size());
            return std::vector<uint8_t>(bin.begin() + long(at), bin.begin() + long(at + n));
        };
        json ef, ea;
        std::vector<uint8_t> coded_again = normal_view(ja, bin_again, &ea);
        CHECK(ea.value("filter", "NONE") == "NONE");
        if (glb) { // the first output's bytes, in its BIN chunk
            json jf = glb_json(out.bytes, &bin_first);
            CHECK(coded_again == normal_view(jf, bin_first, &ef));
        }
        CHECK(gltf::load_morph_document(again_path).primitives[0].normals == p.normals);

        // hdmc decode writes every attribute without meshopt, with the values a meshopt
        // decoder gives (the viewer's reader agrees), within ScenePrecision of the input.
        gltf::Output dec = gltf::decode_file(path, true);
        std::vector<uint8_t> bin;
        json k = glb_json(dec.bytes, &bin);
        auto required_after = k.value("extensionsRequired", std::vector<std::string>());
        CHECK(std::count(required_after.begin(), required_after.end(), "EXT_meshopt_compression") ==
              0);
        const json& kp = k["meshes"][0]["primitives"][0]["attributes"];
        const gltf::ScenePrecision& sp = o.scene_precision;
        std::vector<float> normals = read_floats(k, bin, kp["NORMAL"]);
        CHECK(p.normals == normals);
        double worst_degrees = 0;
        for (size_t i = 0; i < s.V; ++i) {
            const float *a = &normals[i * 3], *b = &s.normal[i * 3];
            double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            double cross = std::hypot(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                                      a[0] * b[1] - a[1] * b[0]);
            worst_degrees = std::max(worst_degrees, std::atan2(cross, dot) * 180 / M_PI);
        }
        CHECK(worst_degrees <= 0.391); // 8-bit components: sqrt(3) * 0.5 / 127 radians
        std::vector<float> uv = read_floats(k, bin, kp["TEXCOORD_0"]);
        for (size_t i = 0; i < uv.size(); ++i)
            CHECK(std::fabs(uv[i] - s.uv[i]) <= std::ldexp(1.0, -sp.texcoord_bits) / 2 + 1e-6);
        std::vector<float> w = read_floats(k, bin, kp["WEIGHTS_0"]);
        for (size_t i = 0; i < w.size(); ++i)
            CHECK(std::fabs(w[i] - s.weights[i]) <= 0.5f / 255 + 1e-6f);
        std::vector<float> color(s.color.begin(), s.color.end());
        for (float& c : color)
            c /= 255;
        CHECK(read_floats(k, bin, kp["COLOR_0"]) == color); // quantized already: exactly
        std::vector<float> joints(s.joints.begin(), s.joints.end());
        CHECK(read_floats(k, bin, kp["JOINTS_0"]) == joints); // integers: lossless
        std::vector<float> offsets(s.offsets.begin(), s.offsets.end());
        CHECK(read_floats(k, bin, kp["_OFFSET"]) == offsets); // signed ones too
    }

    // A non-indexed primitive: the stream supplies an indices accessor too.
    Skinned flat(false);
    std::string flat_in = temp_path("flat.glb"), flat_out = temp_path("flat.hdmc.glb");
    write_bytes(flat_in, flat.glb);
    gltf::Output fo = gltf::encode_file(flat_in, true, o);
    CHECK(fo.report.primitives[0].stream_base);
    json fj = glb_json(fo.bytes);
    const json& fp = fj["meshes"][0]["primitives"][0];
    REQUIRE(fp.contains("indices"));
    CHECK_FALSE(fj["accessors"][fp["indices"].get<size_t>()].contains("bufferView"));
    CHECK_FALSE(fp["extensions"].contains("KHR_draco_mesh_compression"));
    write_bytes(flat_out, fo.bytes);
    gltf::MorphDocument fd = gltf::load_morph_document(flat_out);
    CHECK(triangle_set(fd.primitives[0].indices) == triangle_set(flat.indices));

    // --no-meshopt: the earlier default, a Draco base.
    o.meshopt_attributes = false;
    gltf::Output draco = gltf::encode_file(in, true, o);
    CHECK(draco.report.primitives[0].draco_base);
    CHECK_FALSE(draco.report.primitives[0].stream_base);
    CHECK(glb_json(draco.bytes)["meshes"][0]["primitives"][0]["extensions"].contains(
        "KHR_draco_mesh_compression"));
}

TEST_CASE("glTF: malformed EXT_meshopt_compression views are refused by every entry point") {
    Skinned s;
    std::string in = temp_path("skinned_in.glb");
    write_bytes(in, s.glb);
    gltf::EncodeOptions o;
    o.step = 0.002;
    std::vector<uint8_t> bin;
    json good = glb_json(gltf::encode_file(in, true, o).bytes, &bin);
    // The TEXCOORD_0 view of the output, changed one way at a time.
    size_t view = good["accessors"][good["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"]
                                        .get<size_t>()]["bufferView"];
    auto variant = [&](const char* name, auto change, std::vector<uint8_t> data) {
        json j = good;
        change(j["bufferViews"][view]["extensions"]["EXT_meshopt_compression"], j);
        std::string path = temp_path(std::string(name) + ".glb");
        write_bytes(path, make_glb(j, data));
        return refusal(path);
    };
    auto refused = [&](const char* label, auto change, const std::string& part) {
        std::string m = variant(label, change, bin);
        INFO(std::string(label));
        CHECK_MESSAGE(m.find(part) != std::string::npos, m);
        CHECK_MESSAGE(m.find("bufferViews[" + std::to_string(view) + "]") != std::string::npos, m);
    };
    refused(
        "stride3", [](json& e, json&) { e["byteStride"] = 3; }, "byteStride 3");
    refused(
        "stride260", [](json& e, json&) { e["byteStride"] = 260; }, "byteStride 260");
    refused(
        "mode", [](json& e, json&) { e["mode"] = "POINTS"; }, "mode must be");
    refused(
        "filter", [](json& e, json&) { e["filter"] = "QUATERNION", e["byteStride"] = 12; },
        "filter 'QUATERNION' with byteStride 12");
    refused(
        "unknown-filter", [](json& e, json&) { e["filter"] = "COLOR"; }, "unknown filter");
    refused(
        "triangles-count",
        [](json& e, json&) {
            e["mode"] = "TRIANGLES", e["byteStride"] = 4, e["count"] = 10, e["filter"] = "NONE";
        },
        "not a multiple of 3");
    refused(
        "past-end", [](json& e, json&) { e["byteOffset"] = 1u << 30; }, "past the end");
    refused(
        "buffer", [](json& e, json&) { e["buffer"] = 7; }, "buffer: 7 out of range");
    refused(
        "negative", [](json& e, json&) { e["count"] = -1; }, "not a non-negative integer");
    refused(
        "count", [](json& e, json&) { e["count"] = e["count"].get<size_t>() + 1; },
        "count x byteStride");
    refused(
        "budget", [](json& e, json&) { e["count"] = size_t(1) << 31; }, "memory budget");
    refused(
        "view-stride", [&](json&, json& j) { j["bufferViews"][view]["byteStride"] = 16; },
        "do not fit in");
    // A fallback flag that is not true: the buffer is then an ordinary one whose bytes are
    // missing, and not the BIN chunk, which only buffers[0] can be.
    size_t fallback = good["bufferViews"][view]["buffer"];
    REQUIRE(fallback > 0);
    std::string f = variant(
        "fallback-flag",
        [&](json&, json& j) {
            j["buffers"][fallback]["extensions"]["EXT_meshopt_compression"]["fallback"] = "yes";
        },
        bin);
    CHECK_MESSAGE(
        f.find("buffers[" + std::to_string(fallback) + "].uri: missing") != std::string::npos, f);
    // Damaged data: every byte of the coded TEXCOORD_0 replaced.
    json e = good["bufferViews"][view]["extensions"]["EXT_meshopt_compression"];
    std::vector<uint8_t> damaged = bin;
    for (size_t i = 0; i < e["byteLength"].get<size_t>(); ++i)
        damaged[e["byteOffset"].get<size_t>() + i] = 0xff;
    std::string m = variant(
        "damaged", [](json&, json&) {}, damaged);
    CHECK_MESSAGE(m.find("does not decode") != std::string::npos, m);
    // Unchanged, the same bytes load.
    CHECK(variant(
              "unchanged", [](json&, json&) {}, bin)
              .empty());
}

TEST_CASE("glTF: a NORMAL target accessor that is not VEC3 is refused, also when a stream "
          "supplies it (fuzz_gltf_read finding)") {
    const size_t frames = 4;
    Sample sm(frames);
    size_t V = sm.V;
    std::vector<float>& pos = sm.pos;
    std::vector<uint32_t>& idx = sm.idx;
    gltf::EncodeOptions o;
    for (bool compressed : {true, false}) {
        CAPTURE(compressed);
        gltf::Output out = gltf::build_mesh_cache(pos.data(), V, frames, idx.data(), idx.size() / 3,
                                                  30, {}, true, compressed ? &o : nullptr, true);
        std::vector<uint8_t> bin;
        json j = glb_json(out.bytes, &bin);
        json& target = j["meshes"][0]["primitives"][0]["targets"][0];
        REQUIRE(target.contains("NORMAL"));
        j["accessors"][target["NORMAL"].get<size_t>()]["type"] = "VEC2";
        if (!compressed) // a plain accessor keeps fitting its bufferView with 2 components
            j["bufferViews"]
             [j["accessors"][target["NORMAL"].get<size_t>()]["bufferView"].get<size_t>()]
                 .erase("byteStride");
        std::string path = temp_path(compressed ? "normal-vec2.glb" : "normal-vec2-plain.glb");
        write_bytes(path, make_glb(j, bin));
        std::string m = refusal(path);
        CHECK_MESSAGE(m.find("targets[0].NORMAL: accessor") != std::string::npos, m);
        CHECK_MESSAGE(m.find("is not VEC3") != std::string::npos, m);
    }
}

TEST_CASE("glTF: a morph target without attributes is refused (fuzz_gltf_read finding)") {
    const size_t frames = 4;
    Sample sm(frames);
    size_t V = sm.V;
    std::vector<float>& pos = sm.pos;
    std::vector<uint32_t>& idx = sm.idx;
    gltf::Output out = gltf::build_mesh_cache(pos.data(), V, frames, idx.data(), idx.size() / 3, 30,
                                              {}, true, nullptr);
    std::vector<uint8_t> bin;
    json j = glb_json(out.bytes, &bin);
    j["meshes"][0]["primitives"][0]["targets"][0] = json::object();
    std::string path = temp_path("empty-target.glb");
    write_bytes(path, make_glb(j, bin));
    std::string m = refusal(path);
    CHECK_MESSAGE(m.find("targets[0]: a morph target without attributes") != std::string::npos, m);
}

TEST_CASE("glTF: only a GLB's buffers[0] or an EXT_meshopt_compression fallback has no uri") {
    Skinned s;
    std::vector<uint8_t> bin;
    const json plain = glb_json(s.glb, &bin);
    REQUIRE_FALSE(plain["buffers"][0].contains("uri"));
    auto with_buffer = [&](const std::string& name, const json& buffer) {
        json j = plain;
        j["buffers"].push_back(buffer);
        if (buffer.contains("extensions")) j["extensionsUsed"].push_back("EXT_meshopt_compression");
        std::string path = temp_path(name);
        write_bytes(path, make_glb(j, bin));
        return refusal(path);
    };
    // tinygltf copies the BIN chunk for each: many of them cost the chunk's size many times.
    CHECK(with_buffer("second.glb", {{"byteLength", bin.size()}}) ==
          temp_path("second.glb") + ": buffers[1].uri: missing (only buffers[0] can be the GLB's "
                                    "BIN chunk, and it is no EXT_meshopt_compression fallback)");
    CHECK(with_buffer("fallback.glb",
                      {{"byteLength", 64},
                       {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}) == "");
}
