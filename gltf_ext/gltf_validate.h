// Structural checks of an untrusted glTF document, made on its JSON before tinygltf sees it.
//
// tinygltf drops members of the wrong type silently (a POSITION of "x", an extension that is not
// an object) and does not range-check the indices it stores, so everything this layer later
// dereferences is checked here once: every index names an existing object, every accessor fits
// its bufferView and every bufferView its buffer, and the counts that size allocations fit the
// memory budget. Messages name the object: "meshes[0].primitives[1].indices: accessor 9 of 4".
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

namespace hdmc::gltf::detail {

// Deepest nesting of arrays and objects in a JSON text, counted without parsing it (strings and
// escapes are skipped), so that a hostile depth is refused before any recursive code runs.
// Stops counting at limit + 1.
int json_depth(const char* text, size_t size, int limit);

// Checks the document; returns an empty string when it is sound, else the first problem (one
// line, without the file name). max_memory bounds the decoded data its accessors can claim;
// glb: the document is a GLB's JSON chunk (whose buffers[0] may be the BIN chunk).
std::string validate_document(const nlohmann::json& doc, size_t max_memory, bool glb);

// Whether a buffer is an EXT_meshopt_compression fallback (extensions.EXT_meshopt_compression
// .fallback is true): it may have no uri, and no bufferView reads its bytes plainly.
bool is_meshopt_fallback_buffer(const nlohmann::json& b);

} // namespace hdmc::gltf::detail
