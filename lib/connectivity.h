// Lossless coding of the constant triangle connectivity (paper section 2: "encoded in a
// lossless manner in the first frame using ... range coding"). Paper mode sends each index as
// the zigzag delta from the previous one (Exp-Golomb order 0, adaptive binary models). Best
// mode (version 3) traverses the triangles across shared edges, so that a triangle costs a
// few bits for "which vertex closes it" instead of three indices (docs/FORMAT.md 4.2).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hdmc.h"

namespace hdmc {

// Appends the connectivity payload (see docs/FORMAT.md) to out. traversal: code the triangles
// by a traversal (version 3), which may reorder them and rotate each one (orientation kept);
// otherwise index deltas, which keep them exactly.
void encode_connectivity(std::vector<uint8_t>& out, const uint32_t* indices, size_t index_count,
                         uint32_t vertex_count, bool traversal);

// Decodes exactly index_count indices, each < vertex_count. allow_traversal: the stream's version
// has the traversal method. Returns HDMC_OK or HDMC_ERROR_CORRUPT.
hdmc_result decode_connectivity(uint32_t* indices, size_t index_count, uint32_t vertex_count,
                                const uint8_t* payload, size_t size, bool allow_traversal);

// Upper bound of encode_connectivity's output.
size_t connectivity_bound(size_t index_count);

} // namespace hdmc
