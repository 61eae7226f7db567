// hdmc-view: the controls panel (see ui.h); the readout panel is ui_readout.cpp.

#include "ui.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

#include "app.h"
#include "ui_widgets.h"

namespace hdmc::view {

namespace {

void section_input(AppState& state) {
    const Sequence* s = state.sequence.get();
    if (s)
        ImGui::TextWrapped("%s: %zu vertices, %zu triangles, %zu frames", s->name.c_str(),
                           s->vertex_count, s->indices.size() / 3, s->frame_count);
    else
        ImGui::TextDisabled("nothing loaded");
    ImGui::SetNextItemWidth(-110);
    bool enter = ImGui::InputTextWithHint("##open", "OBJ folder, glTF, .hdmc (or drop one here)",
                                          state.open_path, sizeof state.open_path,
                                          ImGuiInputTextFlags_EnterReturnsTrue);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("A folder of OBJ frames, a .glb/.gltf file or a .hdmc stream (what\n"
                          "`hdmc encode` writes), by path; or drop it onto the window.");
    ImGui::SameLine();
    if ((ImGui::Button("Open") || enter) && state.open_path[0]) {
        state.load_requested = state.open_path;
        state.load_original = state.original_path;
    }
    ImGui::SameLine();
    if (ImGui::Button("Sample")) state.load_requested = "--sample";
    ImGui::SetNextItemWidth(-110);
    enter = ImGui::InputTextWithHint("##original", "original OBJ folder (optional)",
                                     state.original_path, sizeof state.original_path,
                                     ImGuiInputTextFlags_EnterReturnsTrue);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("For a stored stream (.hdmc, compressed glTF): the OBJ frames it was\n"
                          "made from. RMS and the heat map are measured against them; without\n"
                          "them there is nothing to measure against.");
    if (enter && state.open_path[0]) {
        state.load_requested = state.open_path;
        state.load_original = state.original_path;
    }
}

void section_playback(AppState& state) {
    if (!state.sequence) return;
    const int last = int(state.sequence->frame_count) - 1;
    if (ImGui::Button(state.playing ? "Pause" : "Play", ImVec2(60, 0))) {
        if (!state.playing && !state.loop && int(state.frame) == last) state.frame = 0;
        state.playing = !state.playing;
    }
    ImGui::SameLine();
    if (ImGui::ArrowButton("##prev", ImGuiDir_Left) && state.frame > 0) {
        --state.frame;
        state.playing = false;
    }
    ImGui::SameLine();
    if (ImGui::ArrowButton("##next", ImGuiDir_Right) && int(state.frame) < last) {
        ++state.frame;
        state.playing = false;
    }
    ImGui::SameLine();
    ImGui::Checkbox("Loop", &state.loop);
    int frame = int(state.frame);
    ImGui::SetNextItemWidth(-50);
    if (ImGui::SliderInt("frame", &frame, 0, std::max(last, 0))) {
        state.frame = uint32_t(std::clamp(frame, 0, std::max(last, 0)));
    }
    ImGui::SetNextItemWidth(-50);
    ImGui::SliderFloat("fps", &state.fps, 1.0f, 120.0f, "%.0f");
    ImGui::SetNextItemWidth(-50);
    ImGui::SliderFloat("speed", &state.speed, 0.1f, 4.0f, "%.2fx", ImGuiSliderFlags_Logarithmic);
}

void section_encoding(AppState& state) {
    if (!state.sequence) return;
    double lo, hi;
    step_range(*state.sequence, lo, hi);
    const bool normals = !state.sequence->normals.empty();
    ImGui::SetNextItemWidth(normals ? -90 : -70); // room for "normal step"
    if (log_slider("step", &state.step, lo, hi)) state.encode_requested = true;
    if (normals) {
        ImGui::SetNextItemWidth(-90);
        if (log_slider("normal step", &state.normal_step, 1.0 / 4096, 0.25))
            state.encode_requested = true;
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("Quantizer step of the NORMAL stream, in unit-normal units (hdmc\n"
                              "encode --normal-step; default 1/128). Re-encoding the file's own\n"
                              "normals at its step gives them back exactly (0 degrees).");
    }
    ImGui::SetNextItemWidth(-70);
    int structure = int(state.structure);
    if (ImGui::Combo("structure", &structure, kStructureNames, IM_ARRAYSIZE(kStructureNames))) {
        state.structure = hdmc_structure(structure);
        state.encode_requested = true;
    }
    int mode = int(state.mode);
    bool mode_changed = ImGui::RadioButton("paper", &mode, HDMC_MODE_PAPER);
    ImGui::SameLine();
    mode_changed |= ImGui::RadioButton("best (neighbour prediction)", &mode, HDMC_MODE_BEST);
    if (mode_changed && mode != int(state.mode)) {
        state.mode = hdmc_mode(mode);
        state.encode_requested = true;
    }
    if (state.structure == HDMC_STRUCTURE_IBP) {
        ImGui::SetNextItemWidth(-70);
        if (ImGui::SliderInt("B frames", &state.b_frames, 1, 8)) state.encode_requested = true;
    }
    if (state.structure == HDMC_STRUCTURE_LTR) {
        ImGui::SetNextItemWidth(-70);
        if (ImGui::SliderInt("LTR period", &state.ltr_period, 1, 32)) state.encode_requested = true;
    }
    if (state.job.busy) {
        const std::string text = job_text(state.job);
        float f = state.job.total ? float(state.job.done) / float(state.job.total) : 0.0f;
        ImGui::ProgressBar(f, ImVec2(-1, 0), text.c_str());
    }
    const EncodedStream* st = state.stream.get();
    if (!st) return;
    const Sequence& s = *state.sequence;
    if (st->stored) {
        ImGui::TextColored(ImVec4(0.55f, 0.85f, 0.6f, 1), "playing: the stream stored in the file");
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("Its own bytes, step, structure and per-frame bits. Moving a\n"
                              "control re-encodes from %s.",
                              s.has_original ? "the original" : "the file's decoding");
    } else {
        ImGui::TextDisabled("playing: %s in %.0f ms (%s)", stream_origin(s, *st),
                            st->encode_seconds * 1e3,
                            st->options.mode == HDMC_MODE_BEST ? "best" : "paper");
        if (s.stored) {
            if (ImGui::SmallButton("play the stored stream")) state.use_stored_requested = true;
        }
    }
}

// Applies the text field: true when it parsed (then the list is the field's).
void apply_loss_text(AppState& state) {
    std::vector<uint32_t> frames;
    std::string error;
    if (!parse_frame_list(state.loss_text, frames, error)) {
        state.loss_message = error;
        return;
    }
    const size_t count = state.sequence->frame_count;
    size_t before = frames.size();
    frames.erase(
        std::remove_if(frames.begin(), frames.end(), [&](uint32_t f) { return f >= count; }),
        frames.end());
    state.loss_message.clear();
    if (frames.size() != before)
        state.loss_message = "frames from " + std::to_string(count) +
                             " on ignored (the sequence has " + std::to_string(count) + ")";
    state.loss.frames = std::move(frames);
    state.loss_changed = true;
}

void section_loss(AppState& state) {
    if (!state.sequence) return;
    std::vector<uint32_t>& lost = state.loss.frames;
    const uint32_t cur = state.frame;
    const bool dropped = std::binary_search(lost.begin(), lost.end(), cur);
    char label[64];
    std::snprintf(label, sizeof label, "%s frame %u###dropcurrent", dropped ? "Restore" : "Drop",
                  cur);
    if (ImGui::Button(label)) {
        if (dropped)
            lost.erase(std::lower_bound(lost.begin(), lost.end(), cur));
        else
            lost.insert(std::lower_bound(lost.begin(), lost.end(), cur), cur);
        state.loss_changed = true;
        state.loss_message.clear();
    }
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("Treat the current frame's packet as lost: the decoder conceals it, and\n"
                          "every frame predicted from it drifts until the next frame whose\n"
                          "reference chain is intact (an I or LTR frame). Tip: with structure\n"
                          "ltr the damage stops at the next LTR frame; with ipp it never does.");
    ImGui::SameLine();
    if (ImGui::Button("Clear") && !lost.empty()) {
        lost.clear();
        state.loss_changed = true;
        state.loss_message.clear();
    }
    ImGui::SameLine();
    if (ImGui::Button("Heat map: fit to damage")) {
        state.heatmap = true;
        state.heat_kind = AppState::HeatKind::Position; // the damage is measured in positions
        if (const LossAnalysis* a = current_loss(state); a && a->max_error > 0)
            state.heat_scale = float(a->max_error);
    }
    ImGui::SetNextItemWidth(-70);
    if (ImGui::InputTextWithHint("dropped", "frames, e.g. 10, 20-22", state.loss_text,
                                 sizeof state.loss_text, ImGuiInputTextFlags_EnterReturnsTrue) ||
        ImGui::IsItemDeactivatedAfterEdit())
        apply_loss_text(state);
    if (!state.loss_message.empty()) {
        ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 140, 120, 255));
        ImGui::TextWrapped("%s", state.loss_message.c_str());
        ImGui::PopStyleColor();
    }
    int mode = state.loss.concealment == HDMC_CONCEAL_EXTRAPOLATE ? 1 : 0;
    ImGui::TextUnformatted("conceal:");
    ImGui::SameLine();
    bool changed = ImGui::RadioButton("repeat", &mode, 0);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("A lost frame repeats the last decoded frame.");
    ImGui::SameLine();
    changed |= ImGui::RadioButton("extrapolate", &mode, 1);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("A lost frame continues the motion of the two last decoded frames.");
    if (changed) {
        state.loss.concealment = mode ? HDMC_CONCEAL_EXTRAPOLATE : HDMC_CONCEAL_REPEAT;
        if (state.loss.active()) state.loss_changed = true;
    }

    // Which structure confines the damage.
    if (state.structure != HDMC_STRUCTURE_LTR) {
        ImGui::TextDisabled("%s: a loss can spoil all later frames",
                            kStructureNames[state.structure]);
        ImGui::SameLine();
        ImGui::TextDisabled("(?)");
        const char* tip = "Switch the structure to ltr (Encoding): frames between LTR frames are\n"
                          "predicted from the previous one, but each LTR frame only from the\n"
                          "previous LTR frame, so the damage of a lost STR frame ends at the next\n"
                          "LTR frame (every 'LTR period' frames), at some cost in bits.";
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", tip);
        ImGui::SameLine();
        if (ImGui::SmallButton("use ltr")) {
            state.structure = HDMC_STRUCTURE_LTR;
            state.encode_requested = true;
        }
        record(state, "use_ltr");
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", tip);
    } else {
        ImGui::TextDisabled("ltr: the damage ends at the next LTR frame");
        ImGui::SameLine();
        ImGui::TextDisabled("(?)");
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip(
                "Every 'LTR period' frames an LTR frame is predicted from the previous\n"
                "LTR frame only, so a lost STR frame damages the frames up to the next\n"
                "LTR frame and no further. A lost LTR frame (or the I frame) still spoils\n"
                "every later frame: each LTR frame is predicted from the previous one.");
    }

    if (!state.loss.active()) return;
    const LossAnalysis* a = current_loss(state);
    if (!a) {
        ImGui::TextDisabled("measuring the damaged decode ...");
        return;
    }
    if (a->result != HDMC_OK) {
        ImGui::TextColored(ImVec4(1, 0.55f, 0.47f, 1), "the decoder refused the loss: %s",
                           hdmc_result_message(a->result));
        return;
    }
    std::vector<uint32_t> damaged;
    for (size_t i = 0; i < a->status.size(); ++i)
        if (a->status[i] != HDMC_FRAME_EXACT) damaged.push_back(uint32_t(i));
    ImGui::TextWrapped("%u concealed, %u drifted: %zu of %zu frames damaged%s", a->concealed,
                       a->drifted, damaged.size(), a->status.size(), a->complete ? "" : " ...");
    record(state, "loss_damaged");
    std::string list = format_frame_list(damaged);
    if (list.size() > 200) list = list.substr(0, 200) + " ...";
    if (!list.empty()) ImGui::TextWrapped("damaged: %s", list.c_str());
    if (state.stream && state.stream->measured)
        ImGui::Text("max error %.4g (no loss %.4g)", a->max_error, state.stream->metrics.max_error);
    if (!a->complete && state.loss_job.busy)
        ImGui::ProgressBar(
            state.loss_job.total ? float(state.loss_job.done) / float(state.loss_job.total) : 0.0f,
            ImVec2(-1, 0), "measuring");
}

// Scale of the normal-angle heat map: the default 0 ... 5 degrees, auto or manual.
void section_normal_heat(AppState& state) {
    if (state.stream && !state.stream->normal_measured) {
        ImGui::TextDisabled("normal angle: no original normals (--original FILE.glb)");
        return;
    }
    using HS = AppState::HeatScale;
    int m = int(state.normal_heat_mode);
    ImGui::TextUnformatted("scale:");
    ImGui::SameLine();
    char label[32];
    std::snprintf(label, sizeof label, "0 ... %.0f deg", double(kNormalHeatDegrees));
    bool changed = ImGui::RadioButton(label, &m, int(HS::Step));
    ImGui::SameLine();
    changed |= ImGui::RadioButton("auto##normal", &m, int(HS::Auto));
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("0 ... each new stream's largest angle.");
    ImGui::SameLine();
    changed |= ImGui::RadioButton("manual##normal", &m, int(HS::Manual));
    if (changed) {
        state.normal_heat_mode = HS(m);
        if (state.normal_heat_mode == HS::Auto && state.stream)
            state.normal_heat_scale = float(std::max(state.stream->normal_max_degrees, 1e-6));
    }
    double scale = state.normal_heat_scale;
    ImGui::SetNextItemWidth(-50);
    if (log_slider("##normalheatscale", &scale, 0.01, 180.0)) {
        state.normal_heat_scale = float(scale);
        state.normal_heat_mode = HS::Manual;
    }
}

void section_view(AppState& state) {
    int mode = int(state.view_mode);
    ImGui::RadioButton("decoded", &mode, int(ViewMode::Decoded));
    ImGui::SameLine();
    const bool original = !state.sequence || state.sequence->has_original;
    ImGui::RadioButton(original ? "original" : "file's decoding", &mode, int(ViewMode::Original));
    ImGui::SameLine();
    ImGui::RadioButton("side by side", &mode, int(ViewMode::SideBySide));
    state.view_mode = ViewMode(mode);
    ImGui::Checkbox("shaded", &state.shaded);
    ImGui::SameLine();
    ImGui::Checkbox("wireframe", &state.wireframe);
    ImGui::SameLine();
    ImGui::Checkbox("heat map", &state.heatmap);
    using HK = AppState::HeatKind;
    if (state.heatmap && state.sequence && !state.sequence->normals.empty()) {
        // The file has NORMAL targets: their angular error is the second heat map.
        int kind = int(state.heat_kind);
        ImGui::TextUnformatted("show:");
        ImGui::SameLine();
        ImGui::RadioButton("vertex error", &kind, int(HK::Position));
        ImGui::SameLine();
        ImGui::RadioButton("normal angle (degrees)", &kind, int(HK::NormalAngle));
        record(state, "heat_kind");
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("The angle between each vertex's decoded normal (its NORMAL stream)\n"
                              "and the reference's, as hdmc encode and hdmc eval measure it.");
        state.heat_kind = HK(kind);
    }
    if (state.heatmap && state.heat_kind == HK::NormalAngle) {
        section_normal_heat(state);
    } else if (state.heatmap && state.stream && !state.stream->measured) {
        ImGui::TextDisabled("heat map: no original to compare with (--original DIR)");
    } else if (state.heatmap) {
        using HS = AppState::HeatScale;
        int m = int(state.heat_mode);
        ImGui::TextUnformatted("scale:");
        ImGui::SameLine();
        bool changed = ImGui::RadioButton("step units", &m, int(HS::Step));
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("0 ... (0.5 + deadzone) x step: the quantizer's bound on the error\n"
                              "of one coordinate, so colours mean the same at every step.");
        ImGui::SameLine();
        changed |= ImGui::RadioButton("auto", &m, int(HS::Auto));
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("0 ... each new stream's largest error.");
        ImGui::SameLine();
        changed |= ImGui::RadioButton("manual", &m, int(HS::Manual));
        if (changed) {
            state.heat_mode = HS(m);
            if (state.heat_mode == HS::Auto && state.stream)
                state.heat_scale = float(std::max(state.stream->metrics.max_error, 1e-12));
        }
        double hi = state.sequence ? state.sequence->diagonal * 0.1 : 1.0, lo = hi * 1e-6;
        double scale = state.heat_scale;
        ImGui::SetNextItemWidth(-50);
        if (log_slider("##heatscale", &scale, lo, hi)) {
            state.heat_scale = float(scale);
            state.heat_mode = HS::Manual;
        }
    }
    if (ImGui::Button("Reset view (R)")) state.fit_requested = state.reset_angles = true;
    ImGui::SameLine();
    if (ImGui::Checkbox("follow the centre (C)", &state.follow)) state.fit_requested = true;
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("Off: the camera shows the bounding box of every frame, so the mesh\n"
                          "stays in view for the whole animation. On: it follows the centre of\n"
                          "the frame on screen, as close as the largest frame fits.");
}

} // namespace

namespace {

constexpr float kMargin = 10;

// Begins panel `index` of UiLayout: fitted to its content on every frame (so a file that loads
// after the first frame gets the whole panel) at a fixed width, never taller than the window
// below its top edge; only then does it scroll. The right panel stays docked to the right edge.
void begin_panel(AppState& state, int index, const char* title, const char* name, float width,
                 bool right) {
    const ImGuiIO& io = ImGui::GetIO();
    UiLayout& l = state.layout;
    const float top = l.top[index] >= 0 ? std::max(l.top[index], 0.0f) : kMargin;
    const float max_height = std::max(io.DisplaySize.y - top - kMargin, 120.0f);
    ImGuiWindowFlags flags = ImGuiWindowFlags_AlwaysAutoResize;
    if (right) {
        ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - kMargin, kMargin), ImGuiCond_Always,
                                ImVec2(1, 0));
        flags |= ImGuiWindowFlags_NoMove;
    } else {
        ImGui::SetNextWindowPos(ImVec2(kMargin, kMargin), ImGuiCond_FirstUseEver);
    }
    ImGui::SetNextWindowSizeConstraints(ImVec2(width, 0), ImVec2(width, max_height));
    ImGui::SetNextWindowBgAlpha(0.88f);
    ImGui::Begin(title, nullptr, flags);
    l.drawing = name;
}

// Ends panel index, noting where it is.
UiRect end_panel(AppState& state, int index) {
    UiLayout& l = state.layout;
    ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
    UiPanel p;
    p.rect = UiRect{l.drawing, "", pos.x, pos.y, pos.x + size.x, pos.y + size.y};
    p.scroll_max = ImGui::GetScrollMaxY();
    l.panels.push_back(p);
    l.top[index] = pos.y;
    l.drawing.clear();
    ImGui::End();
    return p.rect;
}

} // namespace

void ui_panel(AppState& state) {
    const ImGuiIO& io = ImGui::GetIO();
    UiLayout& layout = state.layout;
    layout.items.clear();
    layout.panels.clear();
    layout.display_w = io.DisplaySize.x;
    layout.display_h = io.DisplaySize.y;

    begin_panel(state, 0, "hdmc-view", "controls", 390, false);
    section_input(state);
    if (ImGui::CollapsingHeader("Playback", ImGuiTreeNodeFlags_DefaultOpen))
        section_playback(state);
    if (ImGui::CollapsingHeader("Encoding", ImGuiTreeNodeFlags_DefaultOpen))
        section_encoding(state);
    if (ImGui::CollapsingHeader("Loss", ImGuiTreeNodeFlags_DefaultOpen)) section_loss(state);
    if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) section_view(state);
    if (ImGui::CollapsingHeader("Keys", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::TextWrapped("Space play/pause, Left/Right step a frame, Home/End first/last, "
                           "R or F reset view, C follow centre, H heat map, N its kind "
                           "(vertex error / normal angle), W wireframe, "
                           "O decoded/original/side by side. Mouse: left drag orbits; right, "
                           "middle or Shift+left drag pans; wheel zooms.");
        record(state, "keys");
    }
    const UiRect left = end_panel(state, 0);

    begin_panel(state, 1, "Readout", "readout", 360, true);
    readout_contents(state);
    const UiRect right = end_panel(state, 1);

    // The 3D view lies between the panels (unless the left one is moved off the left edge).
    state.scene_left = left.x0 < 40 ? left.x1 : 0.0f;
    state.scene_right = right.x0 > state.scene_left + 100 ? right.x0 : io.DisplaySize.x;
}

} // namespace hdmc::view
