// Lossless coding of the constant triangle connectivity (paper section 2: "encoded in a
// lossless manner in the first frame using ... range coding"). Each index is sent as the
// zigzag delta from the previous index, binarised by Exp-Golomb order 0 with one adaptive
// binary model per prefix position and per suffix bit position.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hdmc.h"

namespace hdmc {

// Appends the connectivity payload (see docs/FORMAT.md) to out.
void encode_connectivity(std::vector<uint8_t>& out, const uint32_t* indices, size_t index_count);

// Decodes exactly index_count indices, each < vertex_count. Returns HDMC_OK or HDMC_ERROR_CORRUPT.
hdmc_result decode_connectivity(uint32_t* indices, size_t index_count, uint32_t vertex_count,
                                const uint8_t* payload, size_t size);

// Upper bound of encode_connectivity's output.
size_t connectivity_bound(size_t index_count);

} // namespace hdmc
