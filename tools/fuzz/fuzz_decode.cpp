// libFuzzer target: the whole decoder on arbitrary bytes, as a hostile file would reach it.
// Any crash, sanitizer report or hang is a bug; error returns are the expected outcome.
#include <cstdint>
#include <vector>

#include "hdmc.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    hdmc_stream_info info;
    if (hdmc_read_info(&info, data, size) != HDMC_OK) return 0;
    // Bound the work per input: the fuzzer looks for memory errors, not big allocations.
    if (size_t(info.vertex_count) * info.frame_count > (1u << 20)) return 0;
    std::vector<uint32_t> indices(size_t(info.triangle_count) * 3);
    hdmc_decode_connectivity(indices.data(), indices.size(), data, size);
    hdmc_decoder* d = nullptr;
    if (hdmc_decoder_create(&d, data, size) != HDMC_OK) return 0;
    std::vector<float> frame(size_t(info.vertex_count) * 3);
    // Backwards, to exercise reference-chain decoding as well as sequential reuse.
    for (uint32_t f = info.frame_count; f-- > 0;)
        hdmc_decoder_decode_frame(d, f, frame.data(), frame.size());
    hdmc_decoder_destroy(d);
    return 0;
}
