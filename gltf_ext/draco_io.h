// Internal to hdmc_gltf: the libdraco calls (decoding KHR_draco_mesh_compression primitives,
// encoding a base mesh, and learning the vertex order a Draco decoder produces).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace hdmc::gltf::detail {

struct DracoMesh {
    size_t point_count = 0;
    std::vector<uint32_t> indices;                // triangle list over points
    std::map<int, std::vector<float>> attributes; // unique id -> point_count * components
    std::map<int, int> components;                // unique id -> components
};

// Decodes a Draco mesh. Returns false and sets error on bad data.
bool draco_decode(const uint8_t* data, size_t size, DracoMesh& mesh, std::string& error);

struct DracoAttribute {
    std::string name; // glTF semantic (POSITION, NORMAL, TEXCOORD_0, ...)
    int components = 3;
    bool integer = false;      // JOINTS_n: stored as uint16, not quantised
    int bits = 0;              // quantisation bits (0: none)
    std::vector<float> values; // vertex_count * components
};

struct DracoEncoded {
    std::vector<uint8_t> bytes;            // the Draco stream of the file (no helper attribute)
    std::map<std::string, int> ids;        // glTF semantic -> Draco unique id
    DracoMesh decoded;                     // what a decoder produces from bytes
    std::vector<uint32_t> point_to_vertex; // decoded point -> input vertex
};

// Encodes attributes + triangles. edgebreaker selects the connectivity coder; speed is Draco's
// 0 (best) .. 10 (fastest). With want_order, also learns the decoded vertex order through a
// second encoding that carries each vertex's index. With strict_order the two encodings must
// decode identically (needed when targets follow the order); without it, `decoded` and the
// map come from the second encoding, which has the same per-vertex quantisation error.
// max_memory (0: no limit) bounds what Draco's entropy coder allocates, which grows with the
// quantisation bits. Returns false and sets error on failure, also when Draco cannot code the
// mesh (draco_io.cpp, check_encodable).
bool draco_encode(const std::vector<DracoAttribute>& attributes, size_t vertex_count,
                  const uint32_t* indices, size_t triangle_count, bool edgebreaker, int speed,
                  bool want_order, bool strict_order, size_t max_memory, DracoEncoded& out,
                  std::string& error);

} // namespace hdmc::gltf::detail
