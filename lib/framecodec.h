// The per-frame codec: quantization indices of one frame <-> one packet payload (paper Fig. 2).
// It knows nothing of prediction, transforms or the stream container.
//
// Payload: a flags byte (bit 0 = the paper's "some index is non-zero" bit, bit 1 = raw
// fallback, bits 2..7 = k of an I frame), then the range-coded magnitudes with an EOF after the
// last non-zero index, then the uncoded sign bits. See docs/FORMAT.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hdmc.h"
#include "rangecoder.h"

namespace hdmc {

// Adaptive models of the entropy coder. Paper mode resets them at every frame; HMOCC carries
// them from frame to frame and never rescales them.
struct EntropyModels {
    FrequencyModel symbols;
    FrequencyModel remainder;
    explicit EntropyModels(bool rescale = true) : symbols(3, rescale), remainder(2, rescale) {}
    void reset() {
        symbols.reset();
        remainder.reset();
    }
};

struct MeshPredictor;

struct FrameCoding {
    uint32_t k;              // Golomb-Rice parameter
    bool write_k;            // I frames carry their own k in the flags byte
    bool separate_remainder; // remainder bits use models.remainder
    // Context coding (lib/contexts.h) along this mesh instead of Golomb-Rice with EOF: k,
    // write_k, separate_remainder and models are then unused.
    const MeshPredictor* contexts = nullptr;
    uint32_t step_code = 0; // context coding: written in the flags byte (format::kStepScale)
};

struct FrameCounts {
    uint32_t step_code = 0; // decoded: the frame's step code (context coding)
    uint32_t nonzero = 0;   // non-zero indices
    uint64_t symbols = 0;   // binary symbols through the range coder, EOF included
};

// Appends the payload of q[0..count) to out. models are used as they are (reset them first for
// per-frame adaptation).
FrameCounts encode_frame_payload(std::vector<uint8_t>& out, const int64_t* q, size_t count,
                                 const FrameCoding& coding, EntropyModels& models);

// Decodes a payload into q[0..count). coding.k is used unless the payload carries its own
// (coding.write_k), in which case *k_out receives it. Returns HDMC_OK or HDMC_ERROR_CORRUPT.
hdmc_result decode_frame_payload(int64_t* q, size_t count, const uint8_t* payload, size_t size,
                                 const FrameCoding& coding, EntropyModels& models, uint32_t* k_out,
                                 FrameCounts* counts);

} // namespace hdmc
