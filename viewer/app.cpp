// hdmc-view: the main loop's work (see app.h).

#include "app.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "cli.h" // check_step: the step range `hdmc encode` accepts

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
    if (s.stored) { // a stored step outside the usual span stays reachable
        lo = std::min(lo, s.stored->info.step);
        hi = std::max(hi, s.stored->info.step);
    }
}

double heat_step_scale(const EncodedStream& stream) {
    const hdmc_encode_options& o = stream.options;
    return (0.5 + (o.mode == HDMC_MODE_BEST ? o.deadzone : 0.0)) * stream.info.step;
}

void fit_camera(Camera& camera, const Sequence& s, bool follow, uint32_t frame, float aspect,
                bool reset_angles) {
    float ext[3], centre[3];
    for (int a = 0; a < 3; ++a) {
        ext[a] = s.bbox_max[a] - s.bbox_min[a];
        centre[a] = 0.5f * (s.bbox_min[a] + s.bbox_max[a]);
    }
    if (reset_angles) {
        // A path much longer along z than x (chickenCrossing walks along z) goes across the
        // screen rather than into it.
        camera.yaw = ext[2] > 2 * ext[0] ? 1.57f - 0.45f : 0.6f;
        camera.pitch = 0.35f;
    }
    const float all = 0.5f * std::sqrt(ext[0] * ext[0] + ext[1] * ext[1] + ext[2] * ext[2]);
    camera.scene_radius = std::max(all, 1e-6f);
    if (follow && frame < s.frame_count && s.centres.size() == s.frame_count * 3) {
        // The centre of the frame on screen, as close as the largest single frame fits.
        for (int a = 0; a < 3; ++a)
            camera.target[a] = s.centres[frame * 3 + a];
        camera.radius = std::max(s.frame_radius, 1e-6f);
        camera.scene_radius = 2 * camera.scene_radius; // clipping planes from any target
        camera.distance = camera.radius / std::sin(camera.fov_y * 0.5f) * 1.05f;
        return;
    }
    // The whole animation's box: every corner inside the view at the viewport's aspect (the
    // renderer widens the vertical angle when the view is taller than wide).
    for (int a = 0; a < 3; ++a)
        camera.target[a] = centre[a];
    camera.radius = camera.scene_radius;
    const float cp = std::cos(camera.pitch), sp = std::sin(camera.pitch);
    const float back[3] = {cp * std::sin(camera.yaw), sp, cp * std::cos(camera.yaw)};
    float right[3] = {back[2], 0, -back[0]}; // (0, 1, 0) x back, normalised below
    const float rl = std::max(std::sqrt(right[0] * right[0] + right[2] * right[2]), 1e-6f);
    right[0] /= rl, right[2] /= rl;
    const float up[3] = {back[1] * right[2] - back[2] * right[1],
                         back[2] * right[0] - back[0] * right[2],
                         back[0] * right[1] - back[1] * right[0]};
    aspect = aspect > 0.05f ? aspect : 1.0f;
    float tan_y = std::tan(camera.fov_y * 0.5f), tan_x = tan_y * aspect;
    if (aspect < 1.0f) tan_x = tan_y, tan_y = tan_y / aspect;
    float distance = 0;
    for (int c = 0; c < 8; ++c) {
        float d[3];
        for (int a = 0; a < 3; ++a)
            d[a] = ((c >> a) & 1 ? 0.5f : -0.5f) * ext[a];
        const float x = d[0] * right[0] + d[1] * right[1] + d[2] * right[2];
        const float y = d[0] * up[0] + d[1] * up[1] + d[2] * up[2];
        const float z = d[0] * back[0] + d[1] * back[1] + d[2] * back[2];
        distance = std::max({distance, z + std::fabs(x) / tan_x, z + std::fabs(y) / tan_y});
    }
    camera.distance = std::max(distance * 1.08f, camera.scene_radius * 0.05f);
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

// A new stream plays: decoding restarts, the timing readout starts over, and the heat map's
// scale follows its mode.
void set_stream(AppState& state, Workers& workers, std::shared_ptr<const EncodedStream> stream) {
    state.stream = std::move(stream);
    state.playback_decodes.clear();
    state.seek_ms = -1;
    restart_decoding(state, workers);
    if (state.heat_mode == AppState::HeatScale::Auto && state.stream->measured)
        state.heat_scale = float(std::max(state.stream->metrics.max_error, 1e-12));
    if (state.normal_heat_mode == AppState::HeatScale::Auto && state.stream->normal_measured)
        state.normal_heat_scale = float(std::max(state.stream->normal_max_degrees, 1e-6));
}

// Plays the file's own stream, with the encoding controls showing its parameters.
void play_stored(AppState& state, Workers& workers) {
    const EncodedStream& st = *state.sequence->stored;
    state.step = st.info.step;
    if (!st.normal_bytes.empty()) state.normal_step = st.normal_info.step;
    state.structure = st.info.structure;
    state.mode = st.info.mode;
    if (st.info.b_frames >= 1) state.b_frames = int(std::min<uint32_t>(st.info.b_frames, 8));
    if (st.info.ltr_period >= 1) state.ltr_period = int(std::min<uint32_t>(st.info.ltr_period, 32));
    workers.encoder.cancel(); // a re-encode still running must not replace it
    state.encode_requested = false;
    set_stream(state, workers, state.sequence->stored);
}

void on_loaded(AppState& state, Workers& workers, Renderer& renderer,
               std::shared_ptr<const Sequence> seq, bool keep_step) {
    state.sequence = std::move(seq);
    state.stream.reset();
    state.shown = DecodedFrame{};
    state.shown_valid = false;
    workers.decoder.set_stream(nullptr, nullptr);
    workers.loss.analyse(nullptr, nullptr, state.loss);
    state.loss_analysis.reset();
    const Sequence& s = *state.sequence;
    if (clamp_loss(state.loss, s.frame_count)) {
        ++state.loss.id;
        sync_loss_text(state);
    }
    if (keep_step) {
        try { // the range the CLI accepts, with its message
            cli::check_step(state.step, cli::max_abs_coordinate(s.positions), s.vertex_count,
                            state.source);
        } catch (const std::exception& e) {
            state.error = e.what();
            keep_step = false;
        }
    }
    if (!keep_step) state.step = s.stored ? s.stored->info.step : default_step(s);
    if (!state.keep_normal_step_on_load) state.normal_step = s.normal_step;
    state.keep_normal_step_on_load = false;
    state.frame = std::min<uint32_t>(state.frame, uint32_t(s.frame_count - 1));
    state.frame_clock = 0;
    state.fit_requested = true;
    state.reset_angles = true;
    if (s.stored && !state.reencode_on_load) {
        play_stored(state, workers);
    } else {
        state.encode_requested = true;
    }
    state.reencode_on_load = false;
    if (s.normals.empty()) state.heat_kind = AppState::HeatKind::Position; // nothing else to show
    renderer.set_topology(s.indices, s.vertex_count);
    state.original_uploaded = UINT32_MAX;
}

// The per-vertex values the heat map of state's kind shows for f (null: none, drawn cold).
const float* heat_values(const AppState& state, const DecodedFrame& f) {
    if (state.heat_kind == AppState::HeatKind::NormalAngle)
        return f.normal_error.empty() ? nullptr : f.normal_error.data();
    return f.vertex_error.data();
}

} // namespace

bool heat_measured(const AppState& state) {
    if (!state.stream) return false;
    return state.heat_kind == AppState::HeatKind::NormalAngle ? state.stream->normal_measured
                                                              : state.stream->measured;
}

void note_drawn_frame(AppState& state) {
    std::vector<double>& t = state.drawn_times;
    t.push_back(state.clock);
    t.erase(t.begin(), std::lower_bound(t.begin(), t.end(), state.clock - 1.0));
}

void app_update(AppState& state, Workers& workers, Renderer& renderer, double dt) {
    state.clock += dt;
    if (!state.load_requested.empty()) {
        state.source = state.load_requested;
        state.load_requested.clear();
        state.error.clear();
        workers.encoder.load(state.source, state.load_original);
        state.load_original.clear();
    }

    JobResult r;
    while (workers.encoder.poll(r)) {
        switch (r.kind) {
        case JobResult::Loaded:
            on_loaded(state, workers, renderer, r.sequence, state.keep_step_on_load);
            state.keep_step_on_load = false;
            break;
        case JobResult::Encoded:
            set_stream(state, workers, r.stream);
            break;
        case JobResult::Failed:
            state.error = r.error;
            break;
        }
    }
    if (state.use_stored_requested && state.sequence && state.sequence->stored)
        play_stored(state, workers);
    state.use_stored_requested = false;
    if (state.encode_requested && state.sequence) {
        state.encode_requested = false;
        workers.encoder.encode(state.sequence, encode_options(state), state.normal_step);
    }
    if (state.stream && state.heat_mode == AppState::HeatScale::Step)
        state.heat_scale = float(heat_step_scale(*state.stream));
    if (state.normal_heat_mode == AppState::HeatScale::Step)
        state.normal_heat_scale = kNormalHeatDegrees;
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
        const float w = std::min(state.scene_right, state.layout.display_w) - state.scene_left;
        const float h = state.layout.display_h;
        fit_camera(state.camera, *state.sequence, state.follow, state.frame,
                   w > 0 && h > 0 ? w / h : 1.0f, state.reset_angles);
        state.reset_angles = false;
        state.follow_frame = state.frame;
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
    if (state.follow && state.follow_frame != state.frame &&
        state.sequence->centres.size() == size_t(frame_count) * 3) {
        // Moved by the centre's step, so a pan the user made stays.
        const float* c = state.sequence->centres.data();
        const uint32_t from = std::min(state.follow_frame, frame_count - 1);
        for (int a = 0; a < 3; ++a)
            state.camera.target[a] += c[state.frame * 3 + a] - c[from * 3 + a];
    }
    state.follow_frame = state.frame;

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
                renderer.upload(Renderer::kDecoded, f.positions.data(), heat_values(state, f));
                state.uploaded_heat_kind = state.heat_kind;
                if (f.sequential) {
                    state.playback_decodes.emplace_back(state.clock, f.decode_ms);
                } else {
                    state.seek_ms = f.decode_ms;
                    state.seek_frame = f.frame;
                }
            }
            state.shown = std::move(f);
            state.shown_valid = true;
        }
        if (state.shown_valid && is_current(state, state.shown) && state.shown.result == HDMC_OK &&
            state.uploaded_heat_kind != state.heat_kind) { // the other heat map, same frame
            renderer.upload(Renderer::kDecoded, state.shown.positions.data(),
                            heat_values(state, state.shown));
            state.uploaded_heat_kind = state.heat_kind;
        }
    }
    auto old = [&](const std::pair<double, double>& p) { return p.first < state.clock - 1.0; };
    state.playback_decodes.erase(
        std::remove_if(state.playback_decodes.begin(), state.playback_decodes.end(), old),
        state.playback_decodes.end());
    if (state.original_uploaded != state.frame) {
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
    decoded.heatmap = state.heatmap && heat_measured(state);
    decoded.heat_scale = state.heat_kind == AppState::HeatKind::NormalAngle
                             ? state.normal_heat_scale
                             : state.heat_scale;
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
