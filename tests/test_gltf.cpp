// EXT_hdmc_morph_compression (gltf_ext/gltf_codec.h): round trips within the step's error,
// mesh caches, the shared real assets, and every kind of bad input the issue lists.

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <tuple>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf_codec.h"
#include "hdmc.h"
#include "test_util.h"

using nlohmann::json;
using namespace hdmc;

namespace {

std::string temp_dir() {
    return test_temp_dir("gltf");
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& b) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

std::string base64(const std::vector<uint8_t>& b) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string s;
    for (size_t i = 0; i < b.size(); i += 3) {
        uint32_t v = uint32_t(b[i]) << 16 | (i + 1 < b.size() ? uint32_t(b[i + 1]) << 8 : 0) |
                     (i + 2 < b.size() ? b[i + 2] : 0);
        s += t[v >> 18 & 63];
        s += t[v >> 12 & 63];
        s += i + 1 < b.size() ? t[v >> 6 & 63] : '=';
        s += i + 2 < b.size() ? t[v & 63] : '=';
    }
    return s;
}

void append_floats(std::vector<uint8_t>& bin, const std::vector<float>& v) {
    size_t at = bin.size();
    bin.resize(at + v.size() * 4);
    std::memcpy(&bin[at], v.data(), v.size() * 4);
}

// A quad (4 vertices, 2 triangles) with two POSITION targets in one data-URI buffer:
// bytes 0..47 base, 48..59 indices (+4 padding), 64..111 target 0, 112..159 target 1.
struct Fixture {
    json j;
    std::vector<uint8_t> bin;
    Fixture() {
        append_floats(bin, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
        uint16_t idx[8] = {0, 1, 2, 0, 2, 3, 0, 0};
        bin.resize(64);
        std::memcpy(&bin[48], idx, 16);
        append_floats(bin, {0, 0, 0.5f, 0, 0, 0.25f, 0, 0, 0, 0.1f, 0, 0});
        append_floats(bin, {0, 0, 1, 0, 0, 0.5f, 0, 0, 0, 0.2f, 0, 0});
        j = json::parse(R"({
          "asset": {"version": "2.0"},
          "scenes": [{"nodes": [0]}], "scene": 0,
          "nodes": [{"mesh": 0}],
          "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4,
                                      "targets": [{"POSITION": 2}, {"POSITION": 3}]}],
                      "weights": [0, 0], "extras": {"targetNames": ["a", "b"], "keep": {}}}],
          "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
            {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [0.1,0,0.5]},
            {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [0.2,0,1]}],
          "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 12},
            {"buffer": 0, "byteOffset": 64, "byteLength": 48},
            {"buffer": 0, "byteOffset": 112, "byteLength": 48}],
          "buffers": [{"byteLength": 160}]
        })");
    }
    std::string write(const std::string& name) {
        j["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bin);
        std::string path = temp_dir() + "/" + name;
        std::string text = j.dump();
        write_bytes(path, std::vector<uint8_t>(text.begin(), text.end()));
        return path;
    }
};

std::string error_of(const std::string& path) {
    try {
        gltf::EncodeOptions o;
        gltf::encode_file(path, true, o);
    } catch (const gltf::Error& e) {
        return e.what();
    }
    return "";
}

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// Per target: RMS per coordinate of (base + delta) against the original is at most
// (0.5 + deadzone) * step (best mode quantizes every coordinate's prediction error once, with
// that rounding offset), plus float rounding of positions of magnitude `scale`.
void check_targets_within_step(const gltf::MorphPrimitive& a, const gltf::MorphPrimitive& b,
                               double step, double scale, double deadzone) {
    REQUIRE(a.vertex_count == b.vertex_count);
    REQUIRE(a.target_count == b.target_count);
    size_t n = a.vertex_count * 3;
    for (size_t t = 0; t < a.target_count; ++t) {
        double s = 0;
        for (size_t i = 0; i < n; ++i) {
            double e = double(a.targets[t * n + i]) - double(b.targets[t * n + i]);
            s += e * e;
        }
        double rms_coordinate = std::sqrt(s / double(n));
        CHECK(rms_coordinate <= (0.5 + deadzone) * step * (1 + 1e-6) + 4e-7 * scale);
    }
}

} // namespace

TEST_CASE("glTF: a quad with two targets round-trips within the step and keeps extras") {
    Fixture f;
    std::string in = f.write("quad.gltf");
    gltf::EncodeOptions o;
    o.draco_base = false; // the base passes through exactly
    o.step = 0.01;
    gltf::Output enc = gltf::encode_file(in, true, o);
    REQUIRE(enc.report.primitives.size() == 1);
    CHECK(enc.report.primitives[0].targets == 2);
    std::string packed = temp_dir() + "/quad.hdmc.glb";
    write_bytes(packed, enc.bytes);

    gltf::MorphDocument orig = gltf::load_morph_document(in);
    gltf::MorphDocument comp = gltf::load_morph_document(packed);
    REQUIRE(comp.primitives.size() == 1);
    CHECK(comp.primitives[0].compressed);
    CHECK(comp.primitives[0].target_names == std::vector<std::string>{"a", "b"});
    check_targets_within_step(orig.primitives[0], comp.primitives[0], 0.01, 1.0, o.codec.deadzone);

    gltf::Output dec = gltf::decode_file(packed, false);
    std::string plain = temp_dir() + "/quad.dec.gltf";
    write_bytes(plain, dec.bytes);
    gltf::MorphDocument back = gltf::load_morph_document(plain);
    CHECK_FALSE(back.primitives[0].compressed);
    CHECK(back.primitives[0].targets == comp.primitives[0].targets); // exactly the decoder's output
    json j = json::parse(std::string(dec.bytes.begin(), dec.bytes.end()));
    CHECK(j["meshes"][0]["extras"]["keep"].is_object()); // tinygltf drops empty objects; we do not
    CHECK_FALSE(j.contains("extensionsUsed"));
}

TEST_CASE("glTF: the targets of a compressed primitive share one accessor bounding them all") {
    Fixture f;
    // An accessor after the targets, with extras: it moves down when theirs are merged, and
    // its extras must move with it.
    f.j["accessors"].push_back(json::parse(
        R"({"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "extras": {"tag": 7}})"));
    f.j["accessors"].push_back(
        json::parse(R"({"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"})"));
    f.j["meshes"][0]["primitives"][0]["attributes"]["_TAG"] = 4;
    f.j["meshes"][0]["primitives"][0]["attributes"]["_PLAIN"] = 5;
    std::string in = f.write("quad_shared.gltf");
    gltf::EncodeOptions o;
    o.draco_base = false;
    o.step = 0.01;
    gltf::Output enc = gltf::encode_file(in, false, o);
    json j = json::parse(std::string(enc.bytes.begin(), enc.bytes.end()));
    const json& prim = j["meshes"][0]["primitives"][0];
    int shared = prim["targets"][0]["POSITION"].get<int>();
    CHECK(prim["targets"][1]["POSITION"].get<int>() == shared);
    CHECK(j["accessors"].size() == 5); // one of the two target accessors is gone
    CHECK(j["accessors"][prim["attributes"]["_TAG"].get<int>()]["extras"]["tag"] == 7);
    CHECK_FALSE(j["accessors"][prim["attributes"]["_PLAIN"].get<int>()].contains("extras"));
    CHECK_FALSE(j["accessors"][shared].contains("bufferView"));

    std::string packed = temp_dir() + "/quad_shared.out.gltf";
    write_bytes(packed, enc.bytes);
    gltf::MorphDocument comp = gltf::load_morph_document(packed);
    REQUIRE(comp.primitives.size() == 1);
    const gltf::MorphPrimitive& p = comp.primitives[0];
    // Each target's decoded values lie within the shared bounds.
    for (size_t t = 0; t < p.target_count; ++t)
        for (size_t v = 0; v < p.vertex_count; ++v)
            for (size_t c = 0; c < 3; ++c) {
                double x = p.targets[(t * p.vertex_count + v) * 3 + c];
                CHECK(x >= j["accessors"][shared]["min"][c].get<double>());
                CHECK(x <= j["accessors"][shared]["max"][c].get<double>());
            }
    // The two targets still differ: data follows the target, not the accessor.
    CHECK_FALSE(std::equal(p.targets.begin(), p.targets.begin() + long(p.vertex_count * 3),
                           p.targets.begin() + long(p.vertex_count * 3)));

    gltf::Output dec = gltf::decode_file(packed, false);
    json jd = json::parse(std::string(dec.bytes.begin(), dec.bytes.end()));
    const json& dp = jd["meshes"][0]["primitives"][0];
    CHECK(dp["targets"][0]["POSITION"] != dp["targets"][1]["POSITION"]);
    CHECK(jd["accessors"][dp["attributes"]["_TAG"].get<int>()]["extras"]["tag"] == 7);
    std::string plain = temp_dir() + "/quad_shared.dec.gltf";
    write_bytes(plain, dec.bytes);
    CHECK(gltf::load_morph_document(plain).primitives[0].targets == p.targets);
}

TEST_CASE("glTF: --fallback keeps plain decoded targets and does not require the extension") {
    Fixture f;
    std::string in = f.write("quad_fb.gltf");
    gltf::EncodeOptions o;
    o.fallback = true;
    o.draco_base = false; // a loader without extensions reads it all
    gltf::Output enc = gltf::encode_file(in, false, o);
    json j = json::parse(std::string(enc.bytes.begin(), enc.bytes.end()));
    CHECK(j["extensionsUsed"] == json::array({gltf::kExtensionName}));
    CHECK_FALSE(j.contains("extensionsRequired"));
    CHECK(j["accessors"][2].contains("bufferView"));
    std::string path = temp_dir() + "/quad_fb.out.gltf";
    write_bytes(path, enc.bytes);
    CHECK(gltf::load_morph_document(path).primitives[0].compressed);
}

TEST_CASE("glTF: sparse target accessors are decoded and compressed") {
    Fixture f;
    // Target 1 becomes sparse over zeros: vertex 2 moves by (0, 0, 1).
    uint32_t index = 2;
    float z[3] = {0, 0, 1};
    size_t at = f.bin.size();
    f.bin.resize(at + 16);
    std::memcpy(&f.bin[at], &index, 4);
    std::memcpy(&f.bin[at + 4], z, 12);
    f.j["buffers"][0]["byteLength"] = f.bin.size();
    f.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", 4}});
    f.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at + 4}, {"byteLength", 12}});
    f.j["accessors"][3] = json{{"componentType", 5126},
                               {"count", 4},
                               {"type", "VEC3"},
                               {"min", {0, 0, 0}},
                               {"max", {0, 0, 1}},
                               {"sparse",
                                {{"count", 1},
                                 {"indices", {{"bufferView", 4}, {"componentType", 5125}}},
                                 {"values", {{"bufferView", 5}}}}}};
    std::string in = f.write("sparse.gltf");
    gltf::MorphDocument d = gltf::load_morph_document(in);
    CHECK(d.primitives[0].targets[12 + 8] == 1.0f);
    CHECK(d.primitives[0].targets[12 + 2] == 0.0f);
    gltf::EncodeOptions o;
    o.step = 0.001;
    CHECK(gltf::encode_file(in, true, o).report.primitives.size() == 1);
}

TEST_CASE("glTF: bad input names the object and throws") {
    SUBCASE("bad JSON") {
        std::string path = temp_dir() + "/bad.gltf";
        std::string text = "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [";
        write_bytes(path, std::vector<uint8_t>(text.begin(), text.end()));
        CHECK(contains(error_of(path), "bad JSON"));
    }
    SUBCASE("not glTF 2") {
        Fixture f;
        f.j["asset"]["version"] = "1.0";
        CHECK(contains(error_of(f.write("v1.gltf")), "asset.version"));
    }
    SUBCASE("missing external buffer") {
        Fixture f;
        f.write("x.gltf");
        f.j["buffers"][0]["uri"] = "does-not-exist.bin";
        std::string path = temp_dir() + "/missing.gltf";
        std::string text = f.j.dump();
        write_bytes(path, std::vector<uint8_t>(text.begin(), text.end()));
        CHECK(error_of(path) != "");
    }
    SUBCASE("short buffer") {
        Fixture f;
        f.bin.resize(100);
        std::string e = error_of(f.write("short.gltf"));
        CHECK(e != "");
    }
    SUBCASE("target accessor out of range") {
        Fixture f;
        f.j["meshes"][0]["primitives"][0]["targets"][1]["POSITION"] = 17;
        CHECK(contains(error_of(f.write("acc.gltf")),
                       "meshes[0].primitives[0].targets[1].POSITION: accessor 17 out of range"));
    }
    SUBCASE("bufferView out of range") {
        Fixture f;
        f.j["accessors"][2]["bufferView"] = 9;
        CHECK(contains(error_of(f.write("bv.gltf")), "bufferView 9 out of range"));
    }
    SUBCASE("accessor past the end of its bufferView") {
        Fixture f;
        f.j["accessors"][3]["byteOffset"] = 40;
        CHECK(contains(
            error_of(f.write("past.gltf")),
            "accessors[3]: 4 elements of 12 bytes from byte 40 do not fit in bufferViews[3]"));
    }
    SUBCASE("bufferView past the end of its buffer") {
        Fixture f;
        f.j["bufferViews"][3]["byteLength"] = 4800;
        CHECK(error_of(f.write("bvpast.gltf")) != "");
    }
    SUBCASE("non-triangle primitive with targets: left as it is, the file stays valid") {
        Fixture f;
        f.j["meshes"][0]["primitives"][0]["mode"] = 1;
        gltf::Output enc = gltf::encode_file(f.write("lines.gltf"), false, gltf::EncodeOptions());
        CHECK(enc.report.primitives.empty());
        json j = json::parse(std::string(enc.bytes.begin(), enc.bytes.end()));
        CHECK(j["accessors"][2].contains("bufferView")); // plain targets kept
        CHECK_FALSE(j.contains("extensionsRequired"));
    }
    SUBCASE("target vertex count differs from the base") {
        Fixture f;
        f.j["accessors"][2]["count"] = 3;
        CHECK(contains(error_of(f.write("count.gltf")),
                       "targets[0].POSITION: accessor 2 has 3 vertices, the base has 4"));
    }
    SUBCASE("index out of range") {
        Fixture f;
        uint16_t bad = 9;
        std::memcpy(&f.bin[50], &bad, 2);
        CHECK(
            contains(error_of(f.write("index.gltf")), "meshes[0].primitives[0].indices: index 9"));
    }
    SUBCASE("sparse index out of range") {
        Fixture f;
        uint32_t index = 4;
        size_t at = f.bin.size();
        f.bin.resize(at + 16);
        std::memcpy(&f.bin[at], &index, 4);
        f.j["buffers"][0]["byteLength"] = f.bin.size();
        f.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", 16}});
        f.j["accessors"][3]["sparse"] = {{"count", 1},
                                         {"indices", {{"bufferView", 4}, {"componentType", 5125}}},
                                         {"values", {{"bufferView", 4}, {"byteOffset", 4}}}};
        CHECK(contains(error_of(f.write("sparse_bad.gltf")), ".sparse.indices[0]: 4 >= count 4"));
    }
    SUBCASE("truncated GLB") {
        Fixture f;
        std::string in = f.write("ok.gltf");
        gltf::Output enc = gltf::encode_file(in, true, gltf::EncodeOptions());
        enc.bytes.resize(enc.bytes.size() - 10);
        std::string path = temp_dir() + "/trunc.glb";
        write_bytes(path, enc.bytes);
        CHECK(contains(error_of(path), "GLB"));
    }
    SUBCASE("damaged HDMC stream") {
        Fixture f;
        gltf::EncodeOptions raw; // bufferView 0 stays the base's positions
        raw.draco_base = false;
        gltf::Output enc = gltf::encode_file(f.write("ok2.gltf"), false, raw);
        json j = json::parse(std::string(enc.bytes.begin(), enc.bytes.end()));
        j["meshes"][0]["primitives"][0]["extensions"][gltf::kExtensionName]["bufferView"] =
            0; // the base
        std::string path = temp_dir() + "/damaged.gltf";
        std::string text = j.dump();
        write_bytes(path, std::vector<uint8_t>(text.begin(), text.end()));
        try {
            gltf::decode_file(path, true);
            CHECK(false);
        } catch (const gltf::Error& e) {
            CHECK(contains(e.what(), std::string("meshes[0].primitives[0].extensions.") +
                                         gltf::kExtensionName));
        }
    }
    SUBCASE("extension object of the wrong type") {
        Fixture f;
        f.j["extensionsUsed"] = {gltf::kExtensionName};
        f.j["meshes"][0]["primitives"][0]["extensions"][gltf::kExtensionName] = {
            {"bufferView", "zero"}};
        CHECK(contains(error_of(f.write("ext.gltf")),
                       "EXT_hdmc_morph_compression.bufferView: not an integer index"));
    }
}

TEST_CASE("glTF: mesh cache from the built-in sample") {
    const uint32_t rings = 6, segments = 8, frames = 10;
    size_t V = hdmc_sample_vertex_count(rings, segments);
    std::vector<float> pos(V * 3 * frames);
    std::vector<uint32_t> idx(hdmc_sample_triangle_count(rings, segments) * 3);
    hdmc_generate_sample(pos.data(), idx.data(), rings, segments, frames);
    gltf::EncodeOptions o;
    o.step = 0.002;
    o.draco_base = false;
    gltf::Output out =
        gltf::build_mesh_cache(pos.data(), V, frames, idx.data(), idx.size() / 3, 30, {}, true, &o);
    std::string path = temp_dir() + "/cache.glb";
    write_bytes(path, out.bytes);
    gltf::MorphDocument d = gltf::load_morph_document(path);
    REQUIRE(d.primitives.size() == 1);
    REQUIRE(d.tracks.size() == 1);
    const gltf::WeightsTrack& tr = d.tracks[0];
    CHECK(tr.interpolation == "LINEAR");
    REQUIRE(tr.times.size() == frames);
    REQUIRE(tr.values.size() == frames * (frames - 1));
    for (size_t k = 0; k < frames; ++k)
        for (size_t t = 0; t < frames - 1; ++t)
            CHECK(tr.values[k * (frames - 1) + t] == (k == t + 1 ? 1.0f : 0.0f));
    gltf::MorphPrimitive orig;
    orig.vertex_count = V;
    orig.target_count = frames - 1;
    for (size_t i = V * 3; i < pos.size(); ++i)
        orig.targets.push_back(pos[i] - pos[i % (V * 3)]);
    check_targets_within_step(orig, d.primitives[0], 0.002, 2.0, o.codec.deadzone);
}

TEST_CASE("glTF: shared real assets round-trip within the step") {
    const std::string dir = std::string(HDMC_SHARED_DIR) + "/data/gltf/";
    for (const char* name : {"Horse.glb", "flamingo.glb", "RobotExpressive.glb"}) {
        std::string in = dir + name;
        if (access(in.c_str(), R_OK) != 0) {
            MESSAGE("skipped: " << in << " is absent (needs ../shared)");
            continue;
        }
        CAPTURE(name);
        gltf::EncodeOptions raw;
        raw.draco_base = false;
        gltf::Output enc = gltf::encode_file(in, true, raw);
        std::string packed = temp_dir() + "/" + name + ".hdmc.glb";
        write_bytes(packed, enc.bytes);
        CHECK(enc.bytes.size() < enc.report.in_bytes);
        gltf::MorphDocument a = gltf::load_morph_document(in),
                            b = gltf::load_morph_document(packed);
        REQUIRE(a.primitives.size() == b.primitives.size());
        REQUIRE(a.tracks.size() == b.tracks.size());
        for (size_t i = 0; i < a.tracks.size(); ++i)
            CHECK(a.tracks[i].values == b.tracks[i].values);
        for (size_t p = 0; p < a.primitives.size(); ++p) {
            CHECK(a.primitives[p].base == b.primitives[p].base);
            CHECK(a.primitives[p].indices == b.primitives[p].indices);
            double scale = 0;
            for (float v : a.primitives[p].base)
                scale = std::max(scale, double(std::fabs(v)));
            check_targets_within_step(a.primitives[p], b.primitives[p],
                                      enc.report.primitives[p].step, scale,
                                      gltf::EncodeOptions().codec.deadzone);
        }
        gltf::Output dec = gltf::decode_file(packed, true);
        std::string plain = temp_dir() + "/" + name + ".dec.glb";
        write_bytes(plain, dec.bytes);
        gltf::MorphDocument c = gltf::load_morph_document(plain);
        for (size_t p = 0; p < c.primitives.size(); ++p)
            CHECK(c.primitives[p].targets == b.primitives[p].targets);
    }
}

TEST_CASE("glTF: a dense one-hot weights output becomes sparse with the same values") {
    Fixture f;
    // 9 keys over 2 targets: key k shows target k % 3 - 1 (none when k % 3 == 0).
    std::vector<float> times, weights;
    for (int k = 0; k < 9; ++k) {
        times.push_back(float(k) / 30);
        for (int t = 0; t < 2; ++t)
            weights.push_back(k % 3 == t + 1 ? 1.0f : 0.0f);
    }
    size_t at = f.bin.size();
    append_floats(f.bin, times);
    append_floats(f.bin, weights);
    f.j["buffers"][0]["byteLength"] = f.bin.size();
    f.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", 36}});
    f.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at + 36}, {"byteLength", 72}});
    f.j["accessors"].push_back({{"bufferView", 4},
                                {"componentType", 5126},
                                {"count", 9},
                                {"type", "SCALAR"},
                                {"min", {0}},
                                {"max", {8.0f / 30}}});
    f.j["accessors"].push_back(
        {{"bufferView", 5}, {"componentType", 5126}, {"count", 18}, {"type", "SCALAR"}});
    f.j["animations"] = json::array(
        {{{"samplers", json::array({{{"input", 4}, {"output", 5}}})},
          {"channels",
           json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}})}}});
    std::string in = f.write("dense_weights.gltf");
    gltf::Output enc = gltf::encode_file(in, false, gltf::EncodeOptions());
    json j = json::parse(std::string(enc.bytes.begin(), enc.bytes.end()));
    json out = j["accessors"][j["animations"][0]["samplers"][0]["output"].get<int>()];
    CHECK_FALSE(out.contains("bufferView"));
    CHECK(out["sparse"]["count"] == 6);
    std::string path = temp_dir() + "/dense_weights.out.gltf";
    write_bytes(path, enc.bytes);
    REQUIRE(gltf::load_morph_document(path).tracks.size() == 1);
    CHECK(gltf::load_morph_document(path).tracks[0].values == weights);
}

TEST_CASE("glTF: by default the base is compressed (stream or Draco) and every frame stays "
          "within the step") {
    const uint32_t rings = 5, segments = 7, frames = 6;
    size_t V = hdmc_sample_vertex_count(rings, segments);
    std::vector<float> pos(V * 3 * frames);
    std::vector<uint32_t> idx(hdmc_sample_triangle_count(rings, segments) * 3);
    hdmc_generate_sample(pos.data(), idx.data(), rings, segments, frames);
    for (bool in_stream : {true, false}) {
        CAPTURE(in_stream);
        gltf::EncodeOptions o;
        o.step = 0.002;
        o.base_in_stream = in_stream; // false: --draco-base
        gltf::Output out = gltf::build_mesh_cache(pos.data(), V, frames, idx.data(), idx.size() / 3,
                                                  30, {}, true, &o);
        REQUIRE(out.report.primitives.size() == 1);
        CHECK(out.report.primitives[0].stream_base == in_stream);
        std::string path = temp_dir() + "/cache_base.glb";
        write_bytes(path, out.bytes);
        json j = json::parse(std::string(
            out.bytes.begin() + 20,
            out.bytes.begin() + 20 +
                (out.bytes[12] | out.bytes[13] << 8 | out.bytes[14] << 16 | out.bytes[15] << 24)));
        const json& prim = j["meshes"][0]["primitives"][0];
        // Either way no plain base data remains: nothing is stored twice.
        CHECK_FALSE(
            j["accessors"][prim["attributes"]["POSITION"].get<int>()].contains("bufferView"));
        CHECK_FALSE(j["accessors"][prim["indices"].get<int>()].contains("bufferView"));
        CHECK(prim["extensions"][gltf::kExtensionName].value("base", false) == in_stream);
        gltf::MorphDocument d = gltf::load_morph_document(path);
        REQUIRE(d.primitives.size() == 1);
        const gltf::MorphPrimitive& p = d.primitives[0];
        CHECK(p.draco_base == !in_stream);
        REQUIRE(p.vertex_count == V);
        REQUIRE(p.indices.size() == idx.size());
        // Draco may reorder the vertices: each decoded vertex is matched to the original vertex
        // nearest to its base, and must then follow that vertex in every frame within the
        // position quantisation (2^-14 of the extent) plus the step's bound.
        double extent = 0;
        for (float v : pos)
            extent = std::max(extent, double(std::fabs(v)));
        // (B frames: step * sqrt 2, FORMAT 5.7.)
        double bound = (in_stream ? 0 : 2 * extent * std::ldexp(1.0, -14) * std::sqrt(3.0)) +
                       (0.5 + o.codec.deadzone) * o.step * std::sqrt(2.0) * std::sqrt(3.0) + 1e-5;
        for (size_t v = 0; v < V; ++v) {
            double best = INFINITY;
            for (size_t u = 0; u < V; ++u) {
                double worst = 0;
                for (size_t f = 0; f < frames; ++f) {
                    double e2 = 0;
                    for (int a = 0; a < 3; ++a) {
                        double shown = p.base[v * 3 + size_t(a)] +
                                       (f ? p.targets[((f - 1) * V + v) * 3 + size_t(a)] : 0.0f);
                        double e = shown - pos[(f * V + u) * 3 + size_t(a)];
                        e2 += e * e;
                    }
                    worst = std::max(worst, std::sqrt(e2));
                }
                best = std::min(best, worst);
            }
            CHECK(best <= bound);
        }
        // decode writes the base as plain data, exactly what the loader decoded.
        gltf::Output dec = gltf::decode_file(path, true);
        std::string plain = temp_dir() + "/cache_base.dec.glb";
        write_bytes(plain, dec.bytes);
        gltf::MorphDocument e = gltf::load_morph_document(plain);
        CHECK(e.primitives[0].base == p.base);
        CHECK(e.primitives[0].indices == p.indices);
        CHECK(e.primitives[0].targets == p.targets);
    }
}

namespace {

// Every entry point that reads a file refuses it with an Error naming the file and `part`.
void refused_everywhere(const std::string& path, const std::string& part) {
    auto check = [&](const char* entry, auto&& call) {
        INFO(entry << " on " << path);
        std::string message;
        try {
            call();
        } catch (const gltf::Error& e) {
            message = e.what();
        }
        CHECK(contains(message, path));
        CHECK_MESSAGE(contains(message, part), message);
    };
    check("encode", [&] { gltf::encode_file(path, true, gltf::EncodeOptions()); });
    check("decode", [&] { gltf::decode_file(path, true); });
    check("describe", [&] { gltf::describe_file(path); });
    check("load", [&] { gltf::load_morph_document(path, false); });
}

std::string write_text(const std::string& name, const std::string& text) {
    std::string path = temp_dir() + "/" + name;
    write_bytes(path, std::vector<uint8_t>(text.begin(), text.end()));
    return path;
}

} // namespace

TEST_CASE("glTF: hostile files are refused by every entry point (issue 15 reproducers)") {
    SUBCASE("bufferView index out of range, in accessors, sparse accessors and images") {
        for (int bad : {6, 999, 1000000000}) {
            Fixture f;
            f.j["accessors"][2]["bufferView"] = bad;
            refused_everywhere(f.write("bv_acc.gltf"), "accessors[2].bufferView: bufferView " +
                                                           std::to_string(bad) + " out of range");
        }
        Fixture f;
        f.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 16}});
        f.j["accessors"][3]["sparse"] = {{"count", 1},
                                         {"indices", {{"bufferView", 4}, {"componentType", 5125}}},
                                         {"values", {{"bufferView", 999}}}};
        refused_everywhere(f.write("bv_sparse.gltf"),
                           "accessors[3].sparse.values.bufferView: bufferView 999 out of range");
        Fixture g;
        g.j["images"] = json::array({{{"bufferView", 21958}, {"mimeType", "image/png"}}});
        refused_everywhere(g.write("bv_image.gltf"), "images[0].bufferView: bufferView 21958");
    }
    SUBCASE("every other kind of index") {
        std::vector<std::pair<std::string, json>> cases = {
            {"/bufferViews/0/buffer", 3},
            {"/meshes/0/primitives/0/indices", 40},
            {"/meshes/0/primitives/0/material", 0},
            {"/nodes/0/mesh", 2},
            {"/nodes/0/skin", 0},
            {"/nodes/0/children", json::array({5})},
            {"/scenes/0/nodes", json::array({1})},
            {"/scene", 1},
            {"/textures", json::array({{{"source", 0}}})},
            {"/materials",
             json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}})},
            {"/skins", json::array({{{"joints", json::array({7})}}})},
            {"/animations",
             json::array({{{"samplers", json::array({{{"input", 4}, {"output", 77}}})},
                           {"channels",
                            json::array({{{"sampler", 0},
                                          {"target", {{"node", 0}, {"path", "weights"}}}}})}}})},
            {"/animations",
             json::array({{{"samplers", json::array({{{"input", 4}, {"output", 4}}})},
                           {"channels",
                            json::array({{{"sampler", 3},
                                          {"target", {{"node", 0}, {"path", "weights"}}}}})}}})},
        };
        for (const auto& c : cases) {
            Fixture f; // accessors[4]: key times for the animation cases
            f.j["accessors"].push_back(
                {{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "SCALAR"}});
            f.j[json::json_pointer(c.first)] = c.second;
            refused_everywhere(f.write("index.gltf"), "out of range");
        }
    }
    SUBCASE("an animation channel without a node (tinygltf would drop the animation)") {
        Fixture f;
        f.j["accessors"].push_back(
            {{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "SCALAR"}});
        f.j["animations"] = json::array(
            {{{"samplers", json::array({{{"input", 4}, {"output", 4}}})},
              {"channels", json::array({{{"sampler", 0}, {"target", {{"path", "weights"}}}}})}}});
        refused_everywhere(f.write("no_node.gltf"), "channels[0].target.node: missing");
    }
    SUBCASE("animation data that encode passed through (found by fuzz_gltf_encode)") {
        Fixture f; // key times of type VEC3
        f.j["animations"] = json::array(
            {{{"samplers", json::array({{{"input", 0}, {"output", 0}}})},
              {"channels",
               json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}})}}});
        refused_everywhere(f.write("vec3_times.gltf"), "is not a SCALAR of floats");
        Fixture g; // a weights output whose sparse index is past its count
        uint32_t index = 9;
        size_t at = g.bin.size();
        g.bin.resize(at + 8);
        std::memcpy(&g.bin[at], &index, 4);
        g.j["buffers"][0]["byteLength"] = g.bin.size();
        g.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", 8}});
        g.j["accessors"].push_back(
            {{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "SCALAR"}});
        g.j["accessors"].push_back({{"componentType", 5126},
                                    {"count", 8},
                                    {"type", "SCALAR"},
                                    {"sparse",
                                     {{"count", 1},
                                      {"indices", {{"bufferView", 4}, {"componentType", 5125}}},
                                      {"values", {{"bufferView", 4}, {"byteOffset", 4}}}}}});
        g.j["animations"] = json::array(
            {{{"samplers", json::array({{{"input", 4}, {"output", 5}}})},
              {"channels",
               json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}})}}});
        refused_everywhere(g.write("sparse_output.gltf"),
                           "accessors[5].sparse.indices[0]: 9 >= count 8");
    }
    SUBCASE("an extension not declared in extensionsUsed, a required one not used") {
        Fixture f;
        f.j["meshes"][0]["primitives"][0]["extensions"]["EXT_unknown"] = json::object();
        refused_everywhere(f.write("undeclared.gltf"),
                           "meshes[0].primitives[0].extensions.EXT_unknown: not declared");
        Fixture g;
        g.j["extensionsRequired"] = {"EXT_unknown"};
        refused_everywhere(g.write("required.gltf"), "EXT_unknown is not in extensionsUsed");
    }
    SUBCASE("objects with no glTF members survive as objects (tinygltf writes them as null)") {
        Fixture f; // found by fuzz_gltf_encode: a scene whose only member is unknown
        f.j["scenes"][0] = {{"wodes", {0}}};
        f.j["nodes"].push_back(json::object());
        gltf::Output enc =
            gltf::encode_file(f.write("empty_scene.gltf"), false, gltf::EncodeOptions());
        json j = json::parse(std::string(enc.bytes.begin(), enc.bytes.end()));
        CHECK(j["scenes"][0].is_object());
        CHECK(j["nodes"][1].is_object());
        std::string path = write_text("empty_scene.out.gltf", j.dump());
        CHECK(gltf::load_morph_document(path).primitives.size() == 1);
    }
    SUBCASE("non-finite floats in data only passed through (found by fuzz_gltf_encode)") {
        Fixture f; // key times with a NaN
        size_t at = f.bin.size();
        append_floats(f.bin, {0.0f, std::nanf(""), 1.0f});
        f.j["buffers"][0]["byteLength"] = f.bin.size();
        f.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", 12}});
        f.j["accessors"].push_back(
            {{"bufferView", 4}, {"componentType", 5126}, {"count", 3}, {"type", "SCALAR"}});
        f.j["animations"] = json::array(
            {{{"samplers", json::array({{{"input", 4}, {"output", 4}}})},
              {"channels",
               json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}})}}});
        refused_everywhere(f.write("nan_times.gltf"), "accessors[4]: element 1 is not finite");
    }
    SUBCASE("a node hierarchy with a cycle") {
        Fixture f;
        f.j["nodes"] = json::array({{{"mesh", 0}, {"children", {1}}}, {{"children", {0}}}});
        refused_everywhere(f.write("cycle.gltf"), "cycle");
    }
    SUBCASE("deeply nested JSON: arrays, and objects in asset.extras") {
        std::string deep = R"({"asset": {"version": "2.0"}, "extras": )" + std::string(30000, '[') +
                           std::string(30000, ']') + "}";
        refused_everywhere(write_text("deep_arrays.gltf", deep), "nested deeper than 128");
        std::string objects;
        for (int i = 0; i < 10000; ++i)
            objects += R"({"a": )";
        objects += "1" + std::string(10000, '}');
        refused_everywhere(
            write_text("deep_objects.gltf",
                       R"({"asset": {"version": "2.0", "extras": )" + objects + "}}"),
            "nested deeper than 128");
        Fixture f; // within the limit: fine
        json extras = 1;
        for (int i = 0; i < 100; ++i)
            extras = json{{"a", extras}};
        f.j["asset"]["extras"] = extras;
        CHECK(error_of(f.write("deep_ok.gltf")) == "");
    }
    SUBCASE("counts that claim far more than the file holds") {
        Fixture f;
        f.j["accessors"][2]["count"] = 1 << 28;
        refused_everywhere(f.write("count.gltf"), "do not fit in bufferViews[2]");
        Fixture g; // no bufferView: zeros, but 2^28 VEC3 of them
        g.j["accessors"][2].erase("bufferView");
        g.j["accessors"][2]["count"] = 1 << 28;
        refused_everywhere(g.write("count_zeros.gltf"), "over the memory budget");
        Fixture h; // 200 000 targets all naming one accessor
        json targets = json::array();
        for (int t = 0; t < 200000; ++t)
            targets.push_back({{"POSITION", 2}});
        h.j["meshes"][0]["primitives"][0]["targets"] = targets;
        h.j["meshes"][0].erase("weights");
        gltf::Limits small;
        small.max_memory = 16 << 20;
        std::string path = h.write("targets.gltf");
        CHECK_THROWS_WITH_AS(gltf::decode_file(path, true, small),
                             doctest::Contains("over the memory budget"), gltf::Error);
    }
    SUBCASE("members of the wrong type are refused, not dropped") {
        Fixture f;
        f.j["extensionsUsed"] = {gltf::kExtensionName};
        f.j["meshes"][0]["primitives"][0]["extensions"][gltf::kExtensionName] = 5;
        refused_everywhere(f.write("ext_not_object.gltf"),
                           std::string(".extensions.") + gltf::kExtensionName + ": not an object");
        Fixture g;
        g.j["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] = "x";
        refused_everywhere(g.write("position_x.gltf"), "targets[0].POSITION: not an integer index");
    }
    SUBCASE("attributes whose counts differ") {
        Fixture f;
        f.j["accessors"].push_back(
            {{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}});
        f.j["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 4;
        refused_everywhere(f.write("color.gltf"),
                           "attributes.COLOR_0: accessor 4 has 3 vertices, the base has 4");
    }
    SUBCASE("encode refuses compressed input whose streams fail their checks") {
        Fixture f;
        gltf::Output enc = gltf::encode_file(f.write("c.gltf"), true, gltf::EncodeOptions());
        std::string good = temp_dir() + "/c.glb";
        write_bytes(good, enc.bytes);
        CHECK(error_of(good) == ""); // re-encoding a sound compressed file passes it through
        gltf::Output text = gltf::encode_file(f.write("c2.gltf"), false, gltf::EncodeOptions());
        json j = json::parse(std::string(text.bytes.begin(), text.bytes.end()));
        int view =
            j["meshes"][0]["primitives"][0]["extensions"][gltf::kExtensionName]["bufferView"];
        size_t length = j["bufferViews"][view]["byteLength"];
        // Damage the stream in place: the data URI is rewritten from the decoded buffer.
        std::string uri = j["buffers"][0]["uri"];
        std::vector<uint8_t> bin;
        {
            std::string b64 = uri.substr(uri.find(',') + 1);
            static const std::string t =
                "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
            uint32_t acc = 0;
            int bits = 0;
            for (char c : b64) {
                if (c == '=') break;
                acc = acc << 6 | uint32_t(t.find(c));
                if ((bits += 6) >= 8) bin.push_back(uint8_t(acc >> (bits -= 8)));
            }
        }
        size_t offset = j["bufferViews"][view].value("byteOffset", size_t(0));
        for (int kind = 0; kind < 2; ++kind) {
            json k = j;
            std::vector<uint8_t> b = bin;
            if (kind == 0)
                b[offset + length / 2] ^= 0x10; // a flipped bit: a CRC fails
            else
                k["bufferViews"][view]["byteLength"] = length - 3; // truncated
            k["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(b);
            std::string path = write_text("damaged" + std::to_string(kind) + ".gltf", k.dump());
            refused_everywhere(path, std::string(".extensions.") + gltf::kExtensionName);
        }
    }
}

TEST_CASE(
    "glTF: NORMAL targets get a stream of their own, within the normal step; or are dropped") {
    const uint32_t rings = 6, segments = 9, frames = 8;
    size_t V = hdmc_sample_vertex_count(rings, segments);
    std::vector<float> pos(V * 3 * frames);
    std::vector<uint32_t> idx(hdmc_sample_triangle_count(rings, segments) * 3);
    hdmc_generate_sample(pos.data(), idx.data(), rings, segments, frames);
    gltf::Output plain = gltf::build_mesh_cache(pos.data(), V, frames, idx.data(), idx.size() / 3,
                                                30, {}, true, nullptr, true);
    std::string in = temp_dir() + "/normals.glb";
    write_bytes(in, plain.bytes);
    for (bool draco : {false, true}) {
        CAPTURE(draco);
        gltf::EncodeOptions o;
        o.draco_base = draco;
        o.step = 0.002;
        gltf::Output enc = gltf::encode_file(in, true, o);
        REQUIRE(enc.report.primitives.size() == 1);
        const auto& ats = enc.report.primitives[0].attributes;
        REQUIRE(ats.size() == 1);
        CHECK(ats[0].name == "NORMAL");
        CHECK(ats[0].stream_bytes > 0);
        CHECK(ats[0].stream_bytes * 4 < ats[0].raw_bytes);
        // Each coordinate within (0.5 + deadzone) * step of the input normal (step * sqrt 2 in
        // B frames, FORMAT 5.7): the angle to a unit normal is at most asin of the error's length.
        double bound = std::asin(std::min(1.0, (0.5 + o.codec.deadzone) * o.normal_step *
                                                   std::sqrt(2.0) * std::sqrt(3.0))) *
                       180 / M_PI;
        CHECK(ats[0].max_degrees > 0);
        CHECK(ats[0].max_degrees <= bound * 1.01);
        CHECK(ats[0].mean_degrees <= ats[0].max_degrees);
        std::string packed = temp_dir() + "/normals.hdmc.glb";
        write_bytes(packed, enc.bytes);
        json j = json::parse(std::string(
            enc.bytes.begin() + 20,
            enc.bytes.begin() + 20 +
                (enc.bytes[12] | enc.bytes[13] << 8 | enc.bytes[14] << 16 | enc.bytes[15] << 24)));
        CHECK(j["meshes"][0]["primitives"][0]["extensions"][gltf::kExtensionName]["attributes"]
                  .contains("NORMAL"));
        // decode restores plain NORMAL targets: the input's normals within the bound. Without a
        // Draco base the vertex order is the input's, so they compare one to one.
        gltf::Output dec = gltf::decode_file(packed, true);
        if (!draco) {
            json dj = json::parse(std::string(dec.bytes.begin() + 20,
                                              dec.bytes.begin() + 20 +
                                                  (dec.bytes[12] | dec.bytes[13] << 8 |
                                                   dec.bytes[14] << 16 | dec.bytes[15] << 24)));
            CHECK(dj["meshes"][0]["primitives"][0]["targets"][0].contains("NORMAL"));
            int acc = dj["meshes"][0]["primitives"][0]["targets"][frames - 2]["NORMAL"];
            CHECK(dj["accessors"][acc].contains("bufferView"));
        }
        CHECK(dec.report.primitives[0].attributes.size() == 1);
    }
    gltf::EncodeOptions drop;
    drop.normals = gltf::TargetAttributes::drop;
    gltf::Output dropped = gltf::encode_file(in, true, drop);
    REQUIRE(dropped.report.primitives[0].attributes.size() == 1);
    CHECK(dropped.report.primitives[0].attributes[0].dropped);
    gltf::EncodeOptions compress;
    CHECK(dropped.bytes.size() < gltf::encode_file(in, true, compress).bytes.size());
    std::string path = temp_dir() + "/normals.dropped.glb";
    write_bytes(path, dropped.bytes);
    gltf::Output back = gltf::decode_file(path, true);
    CHECK(back.report.primitives[0].attributes.empty());
}

TEST_CASE("glTF: dropping the normals of a target that has nothing else is refused") {
    // The fixture's quad with a NORMAL attribute; target 1 morphs its normals only.
    Fixture f;
    append_floats(f.bin, {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});
    append_floats(f.bin, {0, 0.1f, 0, 0, 0.1f, 0, 0, 0.1f, 0, 0, 0.1f, 0});
    append_floats(f.bin, {0.1f, 0, 0, 0.1f, 0, 0, 0.1f, 0, 0, 0.1f, 0, 0});
    f.j["buffers"][0]["byteLength"] = f.bin.size();
    for (int i = 0; i < 3; ++i) {
        f.j["bufferViews"].push_back(
            {{"buffer", 0}, {"byteOffset", 160 + 48 * i}, {"byteLength", 48}});
        f.j["accessors"].push_back(
            {{"bufferView", 4 + i}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}});
    }
    json& prim = f.j["meshes"][0]["primitives"][0];
    prim["attributes"]["NORMAL"] = 4;
    prim["targets"] = json::array({{{"POSITION", 2}, {"NORMAL", 5}}, {{"NORMAL", 6}}});
    std::string path = f.write("normal_only_target.gltf");
    gltf::EncodeOptions drop;
    drop.normals = gltf::TargetAttributes::drop;
    CHECK_THROWS_WITH_AS(gltf::encode_file(path, true, drop),
                         doctest::Contains("targets[1]: has only NORMAL"), gltf::Error);
    // The other modes keep the target, and their output loads again.
    for (auto mode : {gltf::TargetAttributes::compress, gltf::TargetAttributes::keep}) {
        gltf::EncodeOptions o;
        o.normals = mode;
        std::string out = temp_dir() + "/normal_only_target.glb";
        write_bytes(out, gltf::encode_file(path, true, o).bytes);
        CHECK(gltf::load_morph_document(out, false).primitives.size() == 1);
    }
}

TEST_CASE("glTF: info decodes every stream as decode does, so it refuses what decode refuses") {
    Fixture f;
    std::string in = f.write("stream_source.gltf");
    for (bool paper : {false, true}) {
        CAPTURE(paper);
        gltf::EncodeOptions o;
        o.step = 0.01;
        o.draco_base = paper; // a paper-mode stream's frames never read its connectivity block
        if (paper) o.codec.mode = HDMC_MODE_PAPER;
        const std::vector<uint8_t> glb = gltf::encode_file(in, true, o).bytes;
        const size_t json_length = size_t(glb[12] | glb[13] << 8 | glb[14] << 16 | glb[15] << 24);
        json j = json::parse(std::string(glb.begin() + 20, glb.begin() + 20 + long(json_length)));
        const json& view =
            j["bufferViews"]
             [j["meshes"][0]["primitives"][0]["extensions"][gltf::kExtensionName]["bufferView"]
                  .get<size_t>()];
        const size_t at = 20 + json_length + 8 + view.value("byteOffset", size_t(0));
        const std::vector<uint8_t> stream(
            glb.begin() + long(at), glb.begin() + long(at + view["byteLength"].get<size_t>()));
        // docs/FORMAT.md 3 and 4: the connectivity method byte, and the last packet's flags byte.
        ByteReader r(stream.data(), stream.size());
        r.skip(format::kHeaderBytes);
        const size_t block = size_t(r.varint());
        const size_t method = r.position();
        r.skip(block + 4);
        size_t flags = 0;
        while (r.remaining()) {
            const uint32_t type = r.u8();
            for (uint32_t i = 0; i <= type >> 4; ++i)
                r.varint(); // index and references
            const size_t length = size_t(r.varint());
            flags = r.position();
            r.skip(length + 4);
        }
        REQUIRE_FALSE(r.failed());
        for (size_t byte : {method, flags}) {
            std::vector<uint8_t> bad = stream;
            bad[byte] = byte == method ? 3 : 0xff;
            refresh_checksums(bad);
            std::vector<uint8_t> file = glb;
            std::copy(bad.begin(), bad.end(), file.begin() + long(at));
            std::string path = temp_dir() + "/undecodable.glb";
            write_bytes(path, file);
            CAPTURE(byte);
            CHECK_THROWS_WITH_AS(gltf::decode_file(path, true), doctest::Contains("corrupt"),
                                 gltf::Error);
            CHECK_THROWS_WITH_AS(gltf::describe_file(path), doctest::Contains("corrupt"),
                                 gltf::Error);
        }
    }
}

TEST_CASE("glTF: meshes the specification forbids are refused by every entry point") {
    SUBCASE("primitives of one mesh with different target counts") {
        for (size_t targets : {size_t(1), size_t(0)}) {
            Fixture f;
            json p = f.j["meshes"][0]["primitives"][0];
            p["targets"].erase(targets);
            if (targets == 0) p.erase("targets");
            f.j["meshes"][0]["primitives"].push_back(p);
            refused_everywhere(f.write("unequal_targets.gltf"),
                               "meshes[0].primitives[1].targets: " + std::to_string(targets) +
                                   " morph targets, meshes[0].primitives[0] has 2");
        }
    }
    SUBCASE("mesh weights of another length") {
        Fixture f;
        f.j["meshes"][0]["weights"] = {0, 0, 0};
        refused_everywhere(f.write("mesh_weights.gltf"),
                           "meshes[0].weights: 3 weights for 2 morph targets");
        Fixture g;
        g.j["meshes"].push_back(
            {{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}, {"weights", {0.5}}});
        refused_everywhere(g.write("weights_without_targets.gltf"),
                           "meshes[1].weights: 1 weights for 0 morph targets");
    }
    SUBCASE("node weights of another length, or without a mesh") {
        Fixture f;
        f.j["nodes"][0]["weights"] = {1};
        refused_everywhere(f.write("node_weights.gltf"),
                           "nodes[0].weights: 1 weights for 2 morph targets");
        Fixture g;
        g.j["nodes"].push_back({{"weights", {1, 1}}});
        refused_everywhere(g.write("node_weights_no_mesh.gltf"),
                           "nodes[1].weights: the node has no mesh");
    }
    SUBCASE("a target attribute the base does not have") {
        Fixture f;
        f.j["meshes"][0]["primitives"][0]["targets"][1]["NORMAL"] = 2;
        refused_everywhere(f.write("normal_target.gltf"),
                           "meshes[0].primitives[0].targets[1].NORMAL: the primitive has no "
                           "NORMAL attribute");
    }
    SUBCASE("the valid forms still load") {
        Fixture f;
        f.j["meshes"][0]["primitives"].push_back(f.j["meshes"][0]["primitives"][0]);
        f.j["nodes"][0]["weights"] = {0.5, 0.5};
        std::string path = f.write("two_primitives.gltf");
        CHECK(gltf::load_morph_document(path, false).primitives.size() == 2);
        CHECK(gltf::encode_file(path, true, gltf::EncodeOptions()).report.primitives.size() == 2);
    }
}

TEST_CASE("glTF: a .gltf buffer without uri is refused before tinygltf") {
    Fixture f;
    f.j["buffers"].push_back({{"byteLength", 16}});
    refused_everywhere(f.write("uriless.gltf"),
                       "buffers[1].uri: missing (a .gltf file has no BIN chunk");
}

TEST_CASE("glTF: every member of the extension object has its schema's type") {
    Fixture f;
    gltf::EncodeOptions o;
    o.step = 0.01;
    o.fine_base = false; // the stream supplies the base: "base" is in the object
    const std::vector<uint8_t> text = gltf::encode_file(f.write("ext_source.gltf"), false, o).bytes;
    const json compressed = json::parse(std::string(text.begin(), text.end()));
    REQUIRE(compressed["meshes"][0]["primitives"][0]["extensions"][gltf::kExtensionName]["base"] ==
            true);
    const std::string w = "meshes[0].primitives[0].extensions.EXT_hdmc_morph_compression";
    const std::vector<std::tuple<std::string, json, std::string>> cases = {
        {"base", nullptr, ".base: not a boolean"}, // tinygltf would drop it: false
        {"base", 1, ".base: not a boolean"},
        {"bufferView", "0", ".bufferView: not an integer index"},
        {"bufferView", nullptr, ".bufferView: not an integer index"},
        {"attributes", json::array(), ".attributes: not an object"},
        {"attributes", {{"NORMAL", "0"}}, ".attributes.NORMAL: not an integer index"},
        {"attributes", {{"COLOR_0", 0}}, ".attributes.COLOR_0: only NORMAL and TANGENT"},
        {"extensions", nullptr, ".extensions: not an object"},
        {"extensions", json::array(), ".extensions: not an object"},
        {"", nullptr, ": not an object"},
    };
    for (const auto& [key, value, message] : cases) {
        CAPTURE(key);
        CAPTURE(value.dump());
        json j = compressed;
        json& ext = j["meshes"][0]["primitives"][0]["extensions"][gltf::kExtensionName];
        (key.empty() ? ext : ext[key]) = value;
        std::string path = write_text("ext_type.gltf", j.dump());
        refused_everywhere(path, w + message);
    }
}
