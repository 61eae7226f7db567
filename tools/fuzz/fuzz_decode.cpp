// libFuzzer target: the whole decoder on arbitrary bytes, as a hostile file would reach it.
// Any crash, sanitizer report or hang is a bug; error returns are the expected outcome.
#include <cstdint>
#include <vector>

#include "hdmc.h"

namespace {

// Bounds the work per input: the fuzzer looks for memory errors, not big allocations.
bool small_enough(const hdmc_stream_info& info) {
    return size_t(info.vertex_count) * info.frame_count <= (1u << 20);
}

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
    if (hdmc_read_info(&info, data, size) == HDMC_OK && small_enough(info)) {
        std::vector<uint32_t> indices(size_t(info.triangle_count) * 3);
        hdmc_decode_connectivity(indices.data(), indices.size(), data, size);
        hdmc_decoder* d = nullptr;
        if (hdmc_decoder_create(&d, data, size) == HDMC_OK) {
            // Backwards, to exercise reference-chain decoding as well as sequential reuse.
            decode_all(d, true);
            hdmc_decoder_destroy(d);
        }
    }
    // The concealing decoder takes damaged streams the strict one refuses: resynchronisation,
    // concealment and drift all run on hostile bytes here.
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    o.concealment = (size & 1) ? HDMC_CONCEAL_EXTRAPOLATE : HDMC_CONCEAL_REPEAT;
    hdmc_decoder* d = nullptr;
    if (hdmc_decoder_create_with_options(&d, data, size, &o) == HDMC_OK) {
        if (small_enough(*hdmc_decoder_info(d))) decode_all(d, size & 2);
        hdmc_decoder_destroy(d);
    }
    return 0;
}
