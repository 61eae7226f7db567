// libFuzzer target: `hdmc encode FRAMES_DIR` on arbitrary bytes: the OBJ sequence reader, then,
// for sequences small enough to keep the fuzzer fast, the encoder and a decode of its stream;
// for a third of the sizes `hdmc compare-iframe FRAMES_DIR` instead (HDMC and Draco on frame 0:
// OBJ text reaches Draco with any float coordinates).
// The input is split at NUL bytes into up to kMaxFrames frames, written as 1.obj, 2.obj ...
// (one piece gives a one-frame sequence). cli::Error and gltf::Error are the expected outcomes
// of bad input; encoder error codes are too. A crash, sanitizer report, escaping exception, hang,
// or a decode that differs from the encoder's reconstruction by one bit is a finding.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "cli.h"
#include "fuzz_file.h"
#include "gltf_codec.h"
#include "hdmc.h"

namespace {

constexpr size_t kMaxFrames = 4;

void encode_and_check(const hdmc::cli::Sequence& s, size_t size) {
    size_t triangles = s.indices.size() / 3;
    // Keeps each run in milliseconds; the encoder's own limits are the stream fuzzer's business.
    if (s.vertex_count * s.frame_count > (1u << 16) || triangles > (1u << 15)) return;
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    // The CLI's default step, so hostile coordinates reach the quantizer as they would there.
    double diagonal = hdmc::cli::bounding_box_diagonal(s);
    o.step = diagonal > 0 ? diagonal / 1000 : 1e-3;
    // The size picks mode and structure, so a one-byte mutation reaches each combination.
    o.mode = (size & 1) ? HDMC_MODE_PAPER : HDMC_MODE_BEST;
    o.structure = hdmc_structure((size >> 1) % 5);

    std::vector<uint8_t> stream(hdmc_encode_bound(s.vertex_count, s.frame_count, triangles));
    std::vector<float> recon(s.positions.size());
    size_t written = 0;
    if (hdmc_encode(stream.data(), stream.size(), &written, s.positions.data(), s.vertex_count,
                    s.frame_count, s.indices.data(), triangles, &o, recon.data(),
                    nullptr) != HDMC_OK)
        return;
    std::vector<float> decoded(s.positions.size());
    hdmc_result r = hdmc_decode(decoded.data(), decoded.size(), stream.data(), written);
    if (r != HDMC_OK) {
        std::fprintf(stderr, "own stream refused by the decoder: %s\n", hdmc_result_message(r));
        std::abort();
    }
    if (std::memcmp(decoded.data(), recon.data(), recon.size() * sizeof(float)) != 0) {
        std::fprintf(stderr, "decoder output differs from the encoder's reconstruction\n");
        std::abort();
    }
}

// `hdmc compare-iframe FRAMES_DIR` at one Draco quantisation picked by the size (the CLI's 8..16
// would cost 9 times as much) and one HDMC step, the CLI's middle one.
void compare_iframe(const hdmc::cli::Sequence& s, size_t size) {
    size_t triangles = s.indices.size() / 3;
    if (s.vertex_count > (1u << 16) || triangles > (1u << 15)) return;
    hdmc::cli::Sequence first;
    first.vertex_count = s.vertex_count;
    first.frame_count = 1;
    first.positions.assign(s.positions.begin(), s.positions.begin() + long(s.vertex_count * 3));
    double diagonal = hdmc::cli::bounding_box_diagonal(first);
    int bits = 1 + int((size / 3) % 30);
    try {
        hdmc::gltf::compare_iframe(first.positions.data(), s.vertex_count, s.indices.data(),
                                   triangles, {diagonal > 0 ? diagonal / 1000 : 1e-3}, bits, bits,
                                   size_t(64) << 20);
    } catch (const hdmc::gltf::Error&) {
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const fuzz::ScratchDir scratch("obj");
    scratch.clear();
    const uint8_t* p = data;
    const uint8_t* end = data + size;
    for (size_t f = 1; f <= kMaxFrames; ++f) {
        const uint8_t* cut = f == kMaxFrames ? end : std::find(p, end, uint8_t(0));
        scratch.write(std::to_string(f) + ".obj", p, size_t(cut - p));
        if (cut == end) break;
        p = cut + 1;
    }
    hdmc::cli::Sequence s;
    try {
        s = hdmc::cli::read_obj_sequence(scratch.path(), true);
    } catch (const hdmc::cli::Error&) {
        return 0;
    }
    if (size % 3 == 0)
        compare_iframe(s, size);
    else
        encode_and_check(s, size);
    return 0;
}
