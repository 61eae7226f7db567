// hdmc-view --bench (see options.h).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "app.h"
#include "cli.h" // check_step: the step range `hdmc encode` accepts
#include "encoder_thread.h"
#include "input.h"
#include "options.h"

namespace hdmc::view {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace

// What the viewer does after a slider move (encode_sequence: hdmc_encode plus the readout's
// metrics) and during playback (hdmc_decoder_decode_frame of consecutive frames), timed on this
// thread. Best of 3 encodes; every frame decoded 3 times over.
int run_bench(const Options& o) {
    std::shared_ptr<Sequence> seq;
    auto t0 = std::chrono::steady_clock::now();
    try {
        seq = load_input(o.input, o.original, [](const char*, size_t, size_t) { return true; });
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hdmc-view: error: %s\n", e.what());
        return 1;
    }
    const double load_s = seconds_since(t0);
    AppState state;
    state.step = o.step_given ? o.step : default_step(*seq);
    try { // the range the CLI accepts, with its message
        cli::check_step(state.step, cli::max_abs_coordinate(seq->positions), seq->vertex_count,
                        o.input);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hdmc-view: error: %s\n", e.what());
        return 2;
    }
    state.structure = o.structure;
    state.mode = o.mode;
    hdmc_encode_options options = encode_options(state);
    double best_encode = 1e30;
    std::shared_ptr<EncodedStream> stream;
    for (int i = 0; i < 3; ++i) {
        std::string error;
        auto t = std::chrono::steady_clock::now();
        stream = encode_sequence(*seq, options, nullptr, nullptr, error);
        if (!stream) {
            std::fprintf(stderr, "hdmc-view: error: %s\n", error.c_str());
            return 1;
        }
        best_encode = std::min(best_encode, seconds_since(t));
    }
    hdmc_decoder* decoder = nullptr;
    if (hdmc_decoder_create(&decoder, stream->bytes.data(), stream->bytes.size()) != HDMC_OK) {
        std::fprintf(stderr, "hdmc-view: error: the stream does not decode\n");
        return 1;
    }
    std::vector<float> frame(seq->vertex_count * 3);
    double total = 0, worst = 0;
    size_t decoded = 0;
    for (int pass = 0; pass < 3; ++pass)
        for (uint32_t f = 0; f < seq->frame_count; ++f) {
            auto t = std::chrono::steady_clock::now();
            int r = hdmc_decoder_decode_frame(decoder, f, frame.data(), frame.size());
            double ms = seconds_since(t) * 1e3;
            if (r != HDMC_OK) {
                std::fprintf(stderr, "hdmc-view: error: frame %u: %s\n", f, hdmc_result_message(r));
                hdmc_decoder_destroy(decoder);
                return 1;
            }
            total += ms;
            worst = std::max(worst, ms);
            ++decoded;
        }
    hdmc_decoder_destroy(decoder);
    const double mean = total / double(decoded);
    std::printf("%s: %zu frames x %zu vertices, loaded in %.2f s\n", seq->name.c_str(),
                seq->frame_count, seq->vertex_count, load_s);
    std::printf(
        "re-encode (step %.4g, %s, %s mode): %.0f ms (best of 3), %zu bytes, %.3f bpvf\n",
        state.step, hdmc_structure_name(o.structure), o.mode == HDMC_MODE_BEST ? "best" : "paper",
        best_encode * 1e3, stream->bytes.size(),
        hdmc_bits_per_vertex_frame(stream->bytes.size(), seq->vertex_count, seq->frame_count));
    std::printf("playback decode: %.3f ms per frame (max %.3f), %.0f frames/s on one core\n", mean,
                worst, 1e3 / mean);
    return 0;
}

} // namespace hdmc::view
