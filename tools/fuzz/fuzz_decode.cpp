// libFuzzer target: the whole decoder on arbitrary bytes, as a hostile file would reach it.
// Any crash, sanitizer report or hang is a bug; error returns are the expected outcome.
#include <cstdint>
#include <vector>

#include "hdmc.h"

namespace {

// The decoders' own memory budget bounds the work per input (a hostile V is refused with
// HDMC_ERROR_MEMORY_LIMIT), so the fuzzer runs the budget path too. Range-coded frames of zeros
// cost next to no bytes, so a few hundred bytes can claim as many vertices as the budget allows:
// at 64 MB such inputs took 0.2 s each and slowed the fuzzer from 2 000 to under 300 inputs/s.
// 16 MB still allows about 10 000 vertices (40 frames: 13 122 in paper mode, 10 297 in best
// mode with 2V triangles); lib/ branches on V's factors (the DCT's plan), not on its size.
constexpr size_t kMaxMemory = size_t(16) << 20;

void decode_all(hdmc_decoder* d, bool backwards) {
    const hdmc_stream_info& info = *hdmc_decoder_info(d);
    std::vector<float> frame(size_t(info.vertex_count) * 3);
    for (uint32_t i = 0; i < info.frame_count; ++i) {
        uint32_t f = backwards ? info.frame_count - 1 - i : i;
        hdmc_decoder_decode_frame(d, f, frame.data(), frame.size());
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    hdmc_stream_info info;
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    o.max_memory = kMaxMemory;
    if (hdmc_read_info(&info, data, size) == HDMC_OK) {
        // The index buffer is the caller's, and the traversal decoder's state is O(V + T):
        // this caller budgets both as hdmc.h says, with best mode's figure.
        hdmc_stream_info as_best = info;
        as_best.mode = HDMC_MODE_BEST;
        if (size_t(info.triangle_count) * 12 + hdmc_decoder_memory(&as_best) <= kMaxMemory) {
            std::vector<uint32_t> indices(size_t(info.triangle_count) * 3);
            hdmc_decode_connectivity(indices.data(), indices.size(), data, size);
        }
        hdmc_decoder* d = nullptr;
        if (hdmc_decoder_create_with_options(&d, data, size, &o) == HDMC_OK) {
            // Backwards, to exercise reference-chain decoding as well as sequential reuse.
            decode_all(d, true);
            hdmc_decoder_destroy(d);
        }
    }
    // The concealing decoder takes damaged streams the strict one refuses: resynchronisation,
    // concealment and drift all run on hostile bytes here.
    o.concealment = (size & 1) ? HDMC_CONCEAL_EXTRAPOLATE : HDMC_CONCEAL_REPEAT;
    hdmc_decoder* d = nullptr;
    if (hdmc_decoder_create_with_options(&d, data, size, &o) == HDMC_OK) {
        decode_all(d, size & 2);
        hdmc_decoder_destroy(d);
    }
    return 0;
}
