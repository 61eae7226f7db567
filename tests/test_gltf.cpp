// EXT_hdmc_morph_compression (gltf_ext/gltf_codec.h): round trips within the step's error,
// mesh caches, the shared real assets, and every kind of bad input the issue lists.

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf_codec.h"
#include "hdmc.h"

using nlohmann::json;
using namespace hdmc;

namespace {

std::string temp_dir() {
    static std::string dir;
    if (dir.empty()) {
        char tmpl[] = "/tmp/hdmc_gltf_test_XXXXXX";
        dir = mkdtemp(tmpl);
    }
    return dir;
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

TEST_CASE("glTF: --fallback keeps plain decoded targets and does not require the extension") {
    Fixture f;
    std::string in = f.write("quad_fb.gltf");
    gltf::EncodeOptions o;
    o.fallback = true;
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
        CHECK(contains(error_of(f.write("past.gltf")),
                       "targets[1].POSITION (accessors[3]): 4 elements from byte 40"));
    }
    SUBCASE("bufferView past the end of its buffer") {
        Fixture f;
        f.j["bufferViews"][3]["byteLength"] = 4800;
        CHECK(error_of(f.write("bvpast.gltf")) != "");
    }
    SUBCASE("non-triangle primitive with targets") {
        Fixture f;
        f.j["meshes"][0]["primitives"][0]["mode"] = 1;
        CHECK(contains(error_of(f.write("lines.gltf")), "meshes[0].primitives[0]: mode 1"));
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
        gltf::Output enc = gltf::encode_file(f.write("ok2.gltf"), false, gltf::EncodeOptions());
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
        f.j["meshes"][0]["primitives"][0]["extensions"][gltf::kExtensionName] = {
            {"bufferView", "zero"}};
        CHECK(contains(error_of(f.write("ext.gltf")), ".bufferView: missing or not a number"));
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
        gltf::Output enc = gltf::encode_file(in, true, gltf::EncodeOptions());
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
