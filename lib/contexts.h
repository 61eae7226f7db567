// Context-adaptive coding of a best-mode frame's indices (format version 3, header flag
// kFlagContextCoding; docs/FORMAT.md 5.7). Replaces the paper's single {0, 1, EOF} model and
// Golomb-Rice parameter: each magnitude is unary coded with one adaptive binary model per unary
// position and per context, the context being how large the already-coded indices around it are
// (its earlier mesh neighbours on the same axis, and the same vertex on the previous axis).
// After neighbour prediction the residual's magnitude is spatially clustered (moving limbs,
// creases), which a single model cannot see.
//
// The frame codec (framecodec.h) frames the result as in paper mode (flags byte, varint size,
// range-coded body) but without separate sign bits: signs are context coded too. Models start
// afresh in every frame, so packets stay independent of each other's statistics.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "meshpredict.h"
#include "rangecoder.h"

namespace hdmc {

// Range codes the frame's 3 * V indices q (axis, then visit rank), every one of them (no EOF):
// magnitude, then the sign of a non-zero one. Returns the binary symbols coded.
uint64_t encode_context_indices(RangeEncoder& rc, const int64_t* q, const MeshPredictor& m);

// Decodes 3 * V indices into q; *symbols receives the binary symbols decoded, *nonzero the
// non-zero indices. Returns false on a code the encoder cannot produce.
bool decode_context_indices(RangeDecoder& rc, int64_t* q, const MeshPredictor& m, uint64_t* symbols,
                            uint64_t* nonzero);

} // namespace hdmc
