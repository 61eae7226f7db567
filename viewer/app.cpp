// hdmc-view: the main loop's work (see app.h).

#include "app.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace hdmc::view {

hdmc_encode_options encode_options(const AppState& state) {
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    o.step = state.step;
    o.structure = state.structure;
    o.mode = state.mode;
    o.b_frames = uint32_t(std::max(1, state.b_frames));
    o.ltr_period = uint32_t(std::max(1, state.ltr_period));
    return o;
}

double default_step(const Sequence& s) {
    return s.diagonal / 1000.0; // the `hdmc encode` default
}

void step_range(const Sequence& s, double& lo, double& hi) {
    lo = s.diagonal * 1e-5;
    hi = s.diagonal * 1e-1;
}

void fit_camera(Camera& camera, const Sequence& s, uint32_t frame) {
    // The frame on screen, not the whole sequence: a character that walks across the scene
    // (chickenCrossing) would otherwise be a speck in the middle of its path.
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    const float* p = s.frame(std::min<size_t>(frame, s.frame_count - 1));
    for (size_t i = 0; i < s.vertex_count * 3; i += 3)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], p[i + a]);
            hi[a] = std::max(hi[a], p[i + a]);
        }
    double r2 = 0;
    for (int a = 0; a < 3; ++a) {
        camera.target[a] = 0.5f * (lo[a] + hi[a]);
        double half = 0.5 * (hi[a] - lo[a]);
        r2 += half * half;
    }
    camera.radius = float(std::max(std::sqrt(r2), 1e-6));
    camera.scene_radius = std::max(camera.radius, float(s.diagonal));
    camera.distance = camera.radius / std::sin(camera.fov_y * 0.5f) * 1.05f;
}

bool is_current(const AppState& state, const DecodedFrame& f) {
    return state.stream && f.generation == state.stream->generation && f.loss_id == state.loss.id;
}

const LossAnalysis* current_loss(const AppState& state) {
    const LossAnalysis* a = state.loss_analysis.get();
    if (!a || !state.stream || !state.loss.active() || a->generation != state.stream->generation ||
        a->loss_id != state.loss.id)
        return nullptr;
    return a;
}

bool parse_frame_list(const std::string& text, std::vector<uint32_t>& frames, std::string& error) {
    frames.clear();
    size_t i = 0;
    auto number = [&](uint32_t& out) {
        if (i >= text.size() || !std::isdigit((unsigned char)text[i])) return false;
        uint64_t x = 0;
        while (i < text.size() && std::isdigit((unsigned char)text[i])) {
            x = x * 10 + uint64_t(text[i++] - '0');
            if (x >= HDMC_MAX_FRAMES) return false;
        }
        out = uint32_t(x);
        return true;
    };
    auto blank = [&] {
        while (i < text.size() && (text[i] == ' ' || text[i] == ',' || text[i] == '\t'))
            ++i;
    };
    for (blank(); i < text.size(); blank()) {
        const size_t start = i;
        uint32_t a = 0, b = 0;
        bool ok = number(a);
        b = a;
        if (ok && i < text.size() && text[i] == '-') {
            ++i;
            ok = number(b) && b >= a;
        }
        if (ok && i < text.size() && text[i] != ' ' && text[i] != ',' && text[i] != '\t')
            ok = false;
        if (!ok) {
            size_t end = text.find_first_of(" ,\t", start);
            error = "not a frame or range: \"" +
                    text.substr(start, end == std::string::npos ? std::string::npos : end - start) +
                    "\"";
            frames.clear();
            return false;
        }
        for (uint64_t f = a; f <= b; ++f)
            frames.push_back(uint32_t(f));
    }
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    return true;
}

std::string format_frame_list(const std::vector<uint32_t>& frames) {
    std::string out;
    for (size_t i = 0; i < frames.size();) {
        size_t j = i;
        while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1)
            ++j;
        char item[32];
        if (j == i)
            std::snprintf(item, sizeof item, "%u", frames[i]);
        else
            std::snprintf(item, sizeof item, "%u-%u", frames[i], frames[j]);
        if (!out.empty()) out += ", ";
        out += item;
        i = j + 1;
    }
    return out;
}

namespace {

// Keeps only the lost frames the sequence has; true when that removed any.
bool clamp_loss(LossSettings& loss, size_t frame_count) {
    auto end = std::remove_if(loss.frames.begin(), loss.frames.end(),
                              [&](uint32_t f) { return f >= frame_count; });
    if (end == loss.frames.end()) return false;
    loss.frames.erase(end, loss.frames.end());
    return true;
}

void sync_loss_text(AppState& state) {
    std::string text = format_frame_list(state.loss.frames);
    if (text.size() >= sizeof state.loss_text) text.clear(); // too long to edit: keep it empty
    std::memcpy(state.loss_text, text.c_str(), text.size() + 1);
}

// The stream or the loss changed: a new decoder for playback, a new measurement of the damage.
void restart_decoding(AppState& state, Workers& workers) {
    state.loss_analysis.reset();
    workers.decoder.set_stream(state.stream, state.sequence, state.loss);
    workers.loss.analyse(state.stream, state.sequence, state.loss);
}

void on_loaded(AppState& state, Workers& workers, Renderer& renderer,
               std::shared_ptr<const Sequence> seq, bool keep_step) {
    state.sequence = std::move(seq);
    state.stream.reset();
    state.shown = DecodedFrame{};
    state.shown_valid = false;
    state.decode_ms_average = 0;
    workers.decoder.set_stream(nullptr, nullptr);
    workers.loss.analyse(nullptr, nullptr, state.loss);
    state.loss_analysis.reset();
    const Sequence& s = *state.sequence;
    if (clamp_loss(state.loss, s.frame_count)) {
        ++state.loss.id;
        sync_loss_text(state);
    }
    double lo, hi;
    step_range(s, lo, hi);
    if (!keep_step || !(state.step >= lo && state.step <= hi)) state.step = default_step(s);
    state.frame = std::min<uint32_t>(state.frame, uint32_t(s.frame_count - 1));
    state.frame_clock = 0;
    state.encode_requested = true;
    state.heat_fit_pending = true;
    state.fit_requested = true;
    renderer.set_topology(s.indices, s.vertex_count);
    state.original_uploaded = UINT32_MAX;
}

} // namespace

void app_update(AppState& state, Workers& workers, Renderer& renderer, double dt) {
    if (!state.load_requested.empty()) {
        state.source = state.load_requested;
        state.load_requested.clear();
        state.error.clear();
        workers.encoder.load(state.source);
    }

    JobResult r;
    while (workers.encoder.poll(r)) {
        switch (r.kind) {
        case JobResult::Loaded:
            on_loaded(state, workers, renderer, r.sequence, state.keep_step_on_load);
            state.keep_step_on_load = false;
            break;
        case JobResult::Encoded:
            state.stream = r.stream;
            restart_decoding(state, workers);
            if (state.heat_fit_pending || state.heat_auto) {
                state.heat_scale = float(std::max(state.stream->metrics.max_error, 1e-12));
                state.heat_fit_pending = false;
            }
            break;
        case JobResult::Failed:
            state.error = r.error;
            break;
        }
    }
    if (state.encode_requested && state.sequence) {
        state.encode_requested = false;
        workers.encoder.encode(state.sequence, encode_options(state));
    }
    state.job = workers.encoder.status();

    if (state.loss_changed) {
        state.loss_changed = false;
        if (state.sequence) clamp_loss(state.loss, state.sequence->frame_count);
        ++state.loss.id;
        sync_loss_text(state);
        if (state.stream) restart_decoding(state, workers);
    }
    std::shared_ptr<const LossAnalysis> analysis;
    while (workers.loss.poll(analysis))
        state.loss_analysis = std::move(analysis);
    state.loss_job = workers.loss.status();

    if (state.fit_requested && state.sequence) {
        fit_camera(state.camera, *state.sequence, state.frame);
        state.fit_requested = false;
    }
    if (!state.sequence) return;
    const uint32_t frame_count = uint32_t(state.sequence->frame_count);

    // Playback: advance one frame per 1/(fps*speed) s, but never past a frame the decoder has
    // not delivered yet, so every frame is seen even when decoding is slower than the clock.
    const bool current_shown =
        !state.stream ||
        (state.shown_valid && is_current(state, state.shown) && state.shown.frame == state.frame);
    if (state.playing && frame_count > 1) {
        state.frame_clock += dt * state.fps * state.speed;
        if (state.frame_clock >= 1.0 && current_shown) {
            state.frame_clock = std::min(state.frame_clock - 1.0, 1.0);
            if (state.frame + 1 < frame_count) {
                ++state.frame;
            } else if (state.loop) {
                state.frame = 0;
            } else {
                state.playing = false;
            }
        }
        state.frame_clock = std::min(state.frame_clock, 1.0);
    } else {
        state.frame_clock = 0;
    }
    state.frame = std::min(state.frame, frame_count - 1);

    if (state.stream) {
        workers.decoder.request(state.frame, state.playing ? 3 : 0, state.loop);
        const bool have =
            state.shown_valid && is_current(state, state.shown) && state.shown.frame == state.frame;
        DecodedFrame f;
        if (!have && workers.decoder.take(state.frame, f)) {
            if (f.result != HDMC_OK) {
                state.error = "frame " + std::to_string(f.frame) +
                              " does not decode: " + hdmc_result_message(f.result);
                state.playing = false;
            } else {
                renderer.upload(Renderer::kDecoded, f.positions.data(), f.vertex_error.data());
                state.decode_ms_average = state.decode_ms_average == 0
                                              ? f.decode_ms
                                              : 0.9 * state.decode_ms_average + 0.1 * f.decode_ms;
            }
            state.shown = std::move(f);
            state.shown_valid = true;
        }
    }
    if (state.original_uploaded != state.frame && state.sequence->has_original) {
        renderer.upload(Renderer::kOriginal, state.sequence->frame(state.frame), nullptr);
        state.original_uploaded = state.frame;
    }
}

void app_draw_scene(const AppState& state, Renderer& renderer, int fb_width, int height,
                    float scale) {
    renderer.clear(fb_width, height);
    if (!state.sequence) return;
    const int x0 = std::clamp(int(state.scene_left * scale), 0, fb_width / 2);
    const int x1 = std::clamp(int(state.scene_right * scale), x0 + 1, fb_width);
    const int width = x1 - x0;
    DrawOptions decoded;
    decoded.shaded = state.shaded;
    decoded.wireframe = state.wireframe;
    decoded.heatmap = state.heatmap && state.sequence->has_original;
    decoded.heat_scale = state.heat_scale;
    DrawOptions original = decoded;
    original.heatmap = false; // the original has no error to show
    // Until the first stream is decoded the original stands in for it.
    const Renderer::Slot decoded_slot =
        renderer.has_vertices(Renderer::kDecoded) ? Renderer::kDecoded : Renderer::kOriginal;
    switch (state.view_mode) {
    case ViewMode::Decoded:
        renderer.draw(decoded_slot, x0, 0, width, height, state.camera,
                      decoded_slot == Renderer::kDecoded ? decoded : original);
        break;
    case ViewMode::Original:
        renderer.draw(Renderer::kOriginal, x0, 0, width, height, state.camera, original);
        break;
    case ViewMode::SideBySide: {
        const int half = width / 2;
        renderer.draw(Renderer::kOriginal, x0, 0, half, height, state.camera, original);
        renderer.draw(decoded_slot, x0 + half, 0, width - half, height, state.camera,
                      decoded_slot == Renderer::kDecoded ? decoded : original);
        break;
    }
    }
}

} // namespace hdmc::view
