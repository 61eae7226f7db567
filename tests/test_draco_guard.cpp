// libdraco's encoder behind draco_io: meshes it cannot code (a quantisation range that
// overflows float or underflows its step, no vertices, no proper triangle, indices past the
// vertices, joints that are not 16-bit integers) end in an error before Draco sees them, never
// in a signal; a valid glTF with such a mesh keeps a plain base under --draco-base.

#include <doctest/doctest.h>

#include <cfloat>
#include <cmath>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "draco_io.h"
#include "gltf_codec.h"
#include "test_util.h"

using namespace hdmc;
using gltf::detail::DracoAttribute;

namespace {

const float kHuge = 1.71e38f; // finite; the range of -kHuge .. kHuge is not

DracoAttribute attribute(const char* name, int components, std::vector<float> values, int bits,
                         bool integer = false) {
    DracoAttribute a;
    a.name = name;
    a.components = components;
    a.values = std::move(values);
    a.bits = bits;
    a.integer = integer;
    return a;
}

// A tetrahedron's four vertices, x of vertex 0 and 1 (or axis `axis`) set to lo, hi.
std::vector<float> tetrahedron(float lo = 0, float hi = 1, int axis = 0) {
    std::vector<float> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    p[size_t(axis)] = lo;
    p[3 + size_t(axis)] = hi;
    return p;
}
// The tetrahedron scaled by s: every axis' range is s.
std::vector<float> scaled(float s) {
    std::vector<float> p = tetrahedron();
    for (float& v : p)
        v *= s;
    return p;
}
const std::vector<uint32_t> kFaces = {0, 1, 2, 0, 2, 3, 1, 3, 2, 0, 3, 1};

// draco_encode both ways (Edgebreaker, sequential); true when both code it.
bool encodes(const std::vector<DracoAttribute>& a, size_t V, const std::vector<uint32_t>& idx,
             std::string& error, size_t max_memory = size_t(64) << 20) {
    for (bool edgebreaker : {true, false}) {
        gltf::detail::DracoEncoded out;
        error.clear();
        if (!gltf::detail::draco_encode(a, V, idx.data(), idx.size() / 3, edgebreaker, 3, true,
                                        false, max_memory, out, error))
            return false;
        for (const auto& kv : out.decoded.attributes)
            for (float v : kv.second)
                REQUIRE(std::isfinite(v));
    }
    return true;
}

std::string temp_path(const std::string& name) {
    return test_temp_dir("draco-guard") + "/" + name;
}

} // namespace

TEST_CASE("draco_encode refuses what Draco cannot code, with a message, not a signal") {
    const float M = FLT_MAX;
    struct Case {
        const char* what;
        std::vector<DracoAttribute> attributes;
        size_t vertices;
        std::vector<uint32_t> faces;
        const char* message; // part of the error
    };
    auto P = [](std::vector<float> v, int bits = 14) { return attribute("POSITION", 3, v, bits); };
    std::vector<float> uv_huge = {0, 0, kHuge, 0, -kHuge, 1, 0, 1};
    std::vector<float> rgba_huge(16, 0.5f);
    rgba_huge[0] = kHuge, rgba_huge[4] = -kHuge;
    std::vector<Case> cases = {
        {"x of +-1.71e38 (the crash)", {P(tetrahedron(-kHuge, kHuge))}, 4, kFaces, "range"},
        {"y overflows, x and z do not", {P(tetrahedron(-kHuge, kHuge, 1))}, 4, kFaces, "range"},
        {"range exactly FLT_MAX", {P(tetrahedron(0, M))}, 4, kFaces, "range"},
        {"-FLT_MAX/2 .. FLT_MAX/2", {P(tetrahedron(-M / 2, M / 2))}, 4, kFaces, "range"},
        {"range 1e-40: step below FLT_MIN", {P(scaled(1e-40f))}, 4, kFaces, "range"},
        {"24 bits of a 1e-33 range", {P(scaled(1e-33f), 24)}, 4, kFaces, "range"},
        {"TEXCOORD_0 of +-1.71e38",
         {P(tetrahedron()), attribute("TEXCOORD_0", 2, uv_huge, 12)},
         4,
         kFaces,
         "TEXCOORD_0"},
        {"COLOR_0 of +-1.71e38",
         {P(tetrahedron()), attribute("COLOR_0", 4, rgba_huge, 12)},
         4,
         kFaces,
         "COLOR_0"},
        {"generic attribute of +-1.71e38",
         {P(tetrahedron()), attribute("_CUSTOM", 4, rgba_huge, 12)},
         4,
         kFaces,
         "_CUSTOM"},
        {"JOINTS_0 beyond 16 bits",
         {P(tetrahedron()), attribute("JOINTS_0", 4, std::vector<float>(16, 70000), 0, true)},
         4,
         kFaces,
         "JOINTS_0"},
        {"JOINTS_0 not integral",
         {P(tetrahedron()), attribute("JOINTS_0", 4, std::vector<float>(16, 1.5f), 0, true)},
         4,
         kFaces,
         "JOINTS_0"},
        {"NaN", {P({NAN, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1})}, 4, kFaces, "finite"},
        {"NORMAL infinite",
         {P(tetrahedron()), attribute("NORMAL", 3, tetrahedron(0, INFINITY), 10)},
         4,
         kFaces,
         "finite"},
        {"no vertices", {P({})}, 0, {}, "no vertices"},
        {"no faces", {P(tetrahedron())}, 4, {}, "no triangle"},
        {"one vertex", {P({1, 2, 3})}, 1, {0, 0, 0}, "no triangle"},
        {"every triangle degenerate", {P(tetrahedron())}, 4, {0, 0, 1, 2, 3, 3}, "no triangle"},
        {"index past the vertices", {P(tetrahedron())}, 4, {0, 1, 4}, "vertex 4 of 4"},
        {"31 bits", {P(tetrahedron(), 31)}, 4, kFaces, "31 bits"},
        {"values short of the count", {P({0, 0, 0})}, 4, kFaces, "values"},
        // Draco's histogram of 4 * 2^30 bytes, over the 64 MB budget
        {"30 bits of a unit range", {P(tetrahedron(), 30)}, 4, kFaces, "memory budget"},
    };
    for (const Case& c : cases) {
        INFO(std::string(c.what));
        std::string error;
        CHECK_FALSE(encodes(c.attributes, c.vertices, c.faces, error));
        CHECK(error.find(c.message) != std::string::npos);
        CHECK(error.find('\n') == std::string::npos);
    }
}

TEST_CASE("draco_encode codes what lies within Draco's float arithmetic") {
    std::string error;
    auto P = [](std::vector<float> v, int bits = 14) {
        return std::vector<DracoAttribute>{attribute("POSITION", 3, v, bits)};
    };
    CHECK(encodes(P(tetrahedron()), 4, kFaces, error));
    // Half of FLT_MAX each way, a range of 1e-30 at 14 bits, 30 bits of a unit range, unquantised
    // +-1.71e38 (nothing to overflow), 30 bits without a memory budget, one degenerate triangle
    // among proper ones, all points equal.
    CHECK(encodes(P(tetrahedron(-FLT_MAX / 4, FLT_MAX / 4)), 4, kFaces, error));
    CHECK(encodes(P(scaled(1e-30f)), 4, kFaces, error));
    CHECK(encodes(P(tetrahedron(), 30), 4, kFaces, error, 0));
    CHECK(encodes(P(tetrahedron(), 24), 4, kFaces, error));
    CHECK(encodes(P(tetrahedron(-kHuge, kHuge), 0), 4, kFaces, error));
    CHECK(encodes(P(tetrahedron()), 4, {0, 0, 1, 0, 1, 2}, error));
    CHECK(encodes(P(std::vector<float>(12, 7.0f)), 4, kFaces, error));
    // Huge normals are fine: the octahedral transform normalises them in double.
    std::vector<DracoAttribute> n = P(tetrahedron());
    n.push_back(attribute("NORMAL", 3, tetrahedron(-kHuge, FLT_MAX), 10));
    CHECK(encodes(n, 4, kFaces, error));
    INFO(error);
}

TEST_CASE("compare_iframe refuses coordinates Draco cannot quantise (no SIGSEGV)") {
    std::vector<float> pos = tetrahedron(-kHuge, kHuge);
    try {
        gltf::compare_iframe(pos.data(), 4, kFaces.data(), kFaces.size() / 3, {1e35}, 8, 9);
        FAIL("compare_iframe accepted a range Draco cannot quantise");
    } catch (const gltf::Error& e) {
        CHECK(std::string(e.what()).find("POSITION") != std::string::npos);
    }
}

TEST_CASE("--draco-base and --no-meshopt keep a plain base where Draco cannot code the mesh") {
    // Two frames of the tetrahedron, x of +-1.71e38: valid glTF whose base Draco cannot quantise.
    std::vector<float> pos = tetrahedron(-kHuge, kHuge);
    std::vector<float> frames = pos;
    for (size_t i = 0; i < pos.size(); ++i)
        frames.push_back(pos[i] + (i % 3 == 2 ? 0.25f : 0.0f));
    for (bool normals : {false, true}) {
        gltf::Output in = gltf::build_mesh_cache(frames.data(), 4, 2, kFaces.data(),
                                                 kFaces.size() / 3, 30, {}, true, nullptr, normals);
        std::string path = temp_path(normals ? "huge-normals.glb" : "huge.glb");
        std::ofstream(path, std::ios::binary)
            .write(reinterpret_cast<const char*>(in.bytes.data()),
                   std::streamsize(in.bytes.size()));
        for (bool draco_base_flag : {true, false}) {
            CAPTURE(normals);
            CAPTURE(draco_base_flag);
            gltf::EncodeOptions o;
            o.auto_structure = false;
            if (draco_base_flag)
                o.base_in_stream = false; // --draco-base
            else
                o.meshopt_attributes = false; // --no-meshopt: Draco only with other attributes
            gltf::Output out = gltf::encode_file(path, true, o);
            REQUIRE(out.report.primitives.size() == 1);
            const gltf::PrimitiveReport& r = out.report.primitives[0];
            CHECK_FALSE(r.draco_base);
            if (draco_base_flag || normals)
                CHECK(r.draco_skipped.find("POSITION: a range of 3.42e+38") != std::string::npos);
            std::string again = temp_path("out.glb");
            std::ofstream(again, std::ios::binary)
                .write(reinterpret_cast<const char*>(out.bytes.data()),
                       std::streamsize(out.bytes.size()));
            gltf::MorphDocument doc = gltf::load_morph_document(again);
            REQUIRE(doc.primitives.size() == 1);
            CHECK(doc.primitives[0].vertex_count == 4);
            // The file's base, coded by the scene's rules: within half the position grid.
            if (!r.stream_base) {
                const double grid =
                    2 * double(kHuge) / std::ldexp(1.0, o.scene_precision.position_bits);
                for (size_t i = 0; i < pos.size(); ++i)
                    CHECK(std::fabs(double(doc.primitives[0].base[i]) - double(pos[i])) <=
                          grid / 2);
            }
        }
    }
}
