// Building a mesh cache (base = frame 0, one morph target per later frame, one-hot weights)
// from a sequence of frames, as `hdmc convert` writes it, and reading a base mesh back.

#include "gltf_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <map>
#include <set>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "gltf_doc.h"

namespace hdmc::gltf {

using namespace detail;

// Unit area-weighted vertex normals of one frame; (0, 0, 1) where a vertex has no area.
static std::vector<float> vertex_normals(const float* p, size_t V, const uint32_t* indices,
                                         size_t triangle_count) {
    std::vector<double> acc(V * 3, 0.0);
    for (size_t t = 0; t < triangle_count; ++t) {
        const uint32_t* v = &indices[t * 3];
        double e1[3], e2[3];
        for (size_t c = 0; c < 3; ++c) {
            e1[c] = double(p[v[1] * 3 + c]) - p[v[0] * 3 + c];
            e2[c] = double(p[v[2] * 3 + c]) - p[v[0] * 3 + c];
        }
        double cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                        e1[0] * e2[1] - e1[1] * e2[0]};
        for (int k = 0; k < 3; ++k)
            for (size_t c = 0; c < 3; ++c)
                acc[v[k] * 3 + c] += cr[c];
    }
    std::vector<float> out(V * 3);
    for (size_t i = 0; i < V; ++i) {
        double l = std::sqrt(acc[i * 3] * acc[i * 3] + acc[i * 3 + 1] * acc[i * 3 + 1] +
                             acc[i * 3 + 2] * acc[i * 3 + 2]);
        for (size_t c = 0; c < 3; ++c)
            out[i * 3 + c] = l > 0 ? float(acc[i * 3 + c] / l) : (c == 2 ? 1.0f : 0.0f);
    }
    return out;
}

Output build_mesh_cache(const float* positions, size_t V, size_t F, const uint32_t* indices,
                        size_t triangle_count, double fps, const std::vector<std::string>& names,
                        bool glb, const EncodeOptions* options, bool with_normals) {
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
    std::vector<float> base_normals;
    if (with_normals) {
        base_normals = vertex_normals(positions, V, indices, triangle_count);
        int a = add_accessor(
            add_pending_view(d, floats(base_normals.data(), n), TINYGLTF_TARGET_ARRAY_BUFFER),
            TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V);
        pr.attributes["NORMAL"] = a;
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
        if (with_normals) {
            std::vector<float> normals = vertex_normals(f, V, indices, triangle_count);
            for (size_t k = 0; k < n; ++k)
                normals[k] -= base_normals[k];
            int na = add_accessor(
                add_pending_view(d, floats(normals.data(), n), TINYGLTF_TARGET_ARRAY_BUFFER),
                TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V);
            pr.targets.back()["NORMAL"] = na;
        }
    }
    tinygltf::Mesh mesh;
    mesh.name = "mesh_cache";
    mesh.primitives.push_back(pr);
    // No mesh.weights: all zero is the default, and the animation sets them from the first key.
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
    if (options) {
        // Frame 0 of a mesh cache is one frame among the others, not a pose of its own: the
        // stream supplies it at the stream's step.
        EncodeOptions o = *options;
        o.fine_base = false;
        out.report = compress_doc(d, o);
        out.report.in_bytes = (F * n + triangle_count * 3) * 4;
    }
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
