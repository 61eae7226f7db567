// Consumer of an installed libhdmc: encodes the built-in sample through the public API, decodes
// it with both decoders and checks the round trip. Exit status 0 = every check passed; each
// failure prints one line.
#include <hdmc.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

static int failures = 0;

static void check(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "consumer: FAIL: %s\n", what);
        ++failures;
    }
}

static bool ok(hdmc_result r, const char* call) {
    if (r != HDMC_OK) std::fprintf(stderr, "consumer: %s: %s\n", call, hdmc_result_message(r));
    check(r == HDMC_OK, call);
    return r == HDMC_OK;
}

int main() {
    const uint32_t rings = 12, segments = 16, frames = 30;
    const size_t V = hdmc_sample_vertex_count(rings, segments);
    const size_t T = hdmc_sample_triangle_count(rings, segments);
    std::vector<float> original(frames * V * 3);
    std::vector<uint32_t> indices(T * 3);
    hdmc_generate_sample(original.data(), indices.data(), rings, segments, frames);

    hdmc_encode_options options;
    hdmc_encode_options_default(&options);
    options.step = 1e-3;
    std::vector<unsigned char> stream(hdmc_encode_bound(V, frames, T));
    std::vector<float> reconstruction(original.size());
    size_t written = 0;
    if (!ok(hdmc_encode(stream.data(), stream.size(), &written, original.data(), V, frames,
                        indices.data(), T, &options, reconstruction.data(), nullptr),
            "hdmc_encode"))
        return 1;

    hdmc_stream_info info;
    if (!ok(hdmc_read_info(&info, stream.data(), written), "hdmc_read_info")) return 1;
    check(info.vertex_count == V && info.frame_count == frames && info.triangle_count == T,
          "stream header counts");
    check(info.total_bytes == written, "stream size");

    std::vector<float> decoded(original.size());
    if (!ok(hdmc_decode(decoded.data(), decoded.size(), stream.data(), written), "hdmc_decode"))
        return 1;
    // The encoder's closed loop predicts exactly what a decoder outputs.
    check(std::memcmp(decoded.data(), reconstruction.data(), decoded.size() * sizeof(float)) == 0,
          "hdmc_decode output == encoder reconstruction");

    // The quantizer's documented bound: (0.5 + deadzone) of the step, B frames at
    // step * 2^(b_step_code / 4); plus float32 rounding of the output.
    double largest = 0, worst = 0;
    for (size_t i = 0; i < original.size(); ++i) {
        largest = std::fmax(largest, std::fabs(double(original[i])));
        worst = std::fmax(worst, std::fabs(double(decoded[i]) - double(original[i])));
    }
    const double bound =
        (0.5 + options.deadzone) * options.step * std::pow(2.0, options.b_step_code / 4.0) +
        largest * std::ldexp(1.0, -23);
    check(worst > 0 && worst <= bound, "every decoded coordinate within the quantizer's bound");

    // Random access through the streaming decoder gives the same frame.
    hdmc_decoder* decoder = nullptr;
    if (!ok(hdmc_decoder_create(&decoder, stream.data(), written), "hdmc_decoder_create")) return 1;
    std::vector<float> frame(V * 3);
    const uint32_t probe = frames / 2 + 1;
    if (ok(hdmc_decoder_decode_frame(decoder, probe, frame.data(), frame.size()),
           "hdmc_decoder_decode_frame"))
        check(std::memcmp(frame.data(), &decoded[probe * V * 3], frame.size() * sizeof(float)) == 0,
              "streaming decoder frame == hdmc_decode frame");
    hdmc_decoder_destroy(decoder);

    std::vector<uint32_t> triangles(T * 3);
    ok(hdmc_decode_connectivity(triangles.data(), triangles.size(), stream.data(), written),
       "hdmc_decode_connectivity");

    // Hostile input comes back as an error code.
    stream[written / 2] ^= 0x5a;
    check(hdmc_decode(decoded.data(), decoded.size(), stream.data(), written) < 0,
          "a damaged stream is rejected");

    if (failures) return 1;
    std::printf("consumer: %zu vertices x %u frames -> %zu bytes, max error %.9g <= %.9g\n", V,
                frames, written, worst, bound);
    return 0;
}
