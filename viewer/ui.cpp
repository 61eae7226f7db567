// hdmc-view: the Dear ImGui interface (see ui.h).

#include "ui.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include <GLFW/glfw3.h> // key codes: ImGui 1.86 indexes io.KeysDown by the backend's codes
#include <imgui.h>

#include "app.h"

namespace hdmc::view {

namespace {

const char* kStructureNames[] = {"ipp", "ibp", "ltr", "hmocc", "base"}; // by hdmc_structure value
const char* kFrameTypeNames[] = {"I", "P", "B", "LTR", "STR"};

std::string human_bytes(double bytes) {
    char buf[64];
    if (bytes < 1024)
        std::snprintf(buf, sizeof buf, "%.0f B", bytes);
    else if (bytes < 1024 * 1024)
        std::snprintf(buf, sizeof buf, "%.1f KiB", bytes / 1024);
    else
        std::snprintf(buf, sizeof buf, "%.2f MiB", bytes / (1024 * 1024));
    return buf;
}

void row(const char* label, const char* fmt, ...) IM_FMTARGS(2);
void row(const char* label, const char* fmt, ...) {
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::TextUnformatted(label);
    ImGui::TableSetColumnIndex(1);
    va_list args;
    va_start(args, fmt);
    ImGui::TextV(fmt, args);
    va_end(args);
}

const ImU32 kStatusColours[3] = {IM_COL32(70, 150, 90, 255),   // exact
                                 IM_COL32(235, 70, 55, 255),   // concealed
                                 IM_COL32(245, 165, 40, 255)}; // drifted
const char* kStatusNames[3] = {"exact", "concealed", "drifted"};

// A PlotLines of values with the current frame marked; clicking it seeks there. Optionally
// `under` (same length) is drawn in grey on the same scale (the clean decode under a loss), and
// `status` (hdmc_frame_status per frame) as a strip of colours below, with the I/LTR frames of
// `frames` ticked above it.
void frame_plot(AppState& state, const char* label, const std::vector<float>& values,
                const char* overlay, const std::vector<float>* under = nullptr,
                const std::vector<uint8_t>* status = nullptr,
                const std::vector<hdmc_frame_info>* frames = nullptr) {
    if (values.empty()) return;
    float hi = *std::max_element(values.begin(), values.end());
    if (under && under->size() == values.size())
        hi = std::max(hi, *std::max_element(under->begin(), under->end()));
    else
        under = nullptr;
    if (!(hi > 0)) hi = 1e-12f;
    const float scale_max = hi * 1.08f;
    ImGui::PlotLines(label, values.data(), int(values.size()), 0, overlay, 0.0f, scale_max,
                     ImVec2(0, 70));
    ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    // The labels are hidden ("##"), so the item is exactly the plot's frame.
    const float width = b.x - a.x;
    ImVec2 pad = ImGui::GetStyle().FramePadding;
    float x0 = a.x + pad.x, x1 = a.x + width - pad.x;
    const size_t n = values.size();
    auto x_of = [&](double i) { return float(x0 + (n > 1 ? i / double(n - 1) : 0.5) * (x1 - x0)); };
    ImDrawList* dl = ImGui::GetWindowDrawList();
    if (under) {
        const float y0 = a.y + pad.y, y1 = b.y - pad.y;
        for (size_t i = 0; i + 1 < n; ++i) {
            auto y_of = [&](float v) {
                return y1 - std::clamp(v / scale_max, 0.0f, 1.0f) * (y1 - y0);
            };
            dl->AddLine(ImVec2(x_of(double(i)), y_of((*under)[i])),
                        ImVec2(x_of(double(i + 1)), y_of((*under)[i + 1])),
                        IM_COL32(170, 170, 180, 200), 1.0f);
        }
    }
    float x = x_of(double(std::min<size_t>(state.frame, n - 1)));
    dl->AddLine(ImVec2(x, a.y + pad.y), ImVec2(x, b.y - pad.y), IM_COL32(255, 90, 60, 255), 2.0f);
    float bottom = b.y;
    if (status && status->size() == n) {
        // The strip: one cell per frame centred on its plot position.
        const float top = b.y + 2, h = 11;
        ImGui::Dummy(ImVec2(width, h + 4));
        for (size_t i = 0; i < n; ++i) {
            float l = std::max(x0, x_of(double(i) - 0.5)), r = std::min(x1, x_of(double(i) + 0.5));
            dl->AddRectFilled(ImVec2(l, top), ImVec2(std::max(r, l + 1), top + h),
                              kStatusColours[std::min<unsigned>((*status)[i], 2)]);
        }
        if (frames && frames->size() == n)
            for (size_t i = 0; i < n; ++i) {
                hdmc_frame_type t = (*frames)[i].type;
                if (t != HDMC_FRAME_I && t != HDMC_FRAME_LTR) continue;
                float xi = x_of(double(i));
                dl->AddLine(ImVec2(xi, top - 1), ImVec2(xi, top + h + 2),
                            IM_COL32(235, 235, 240, 255), 1.0f);
            }
        dl->AddLine(ImVec2(x, top), ImVec2(x, top + h), IM_COL32(255, 90, 60, 255), 2.0f);
        bottom = top + h;
    }
    if (ImGui::IsMouseHoveringRect(ImVec2(x0, a.y), ImVec2(x1, bottom)) && n > 1) {
        float u = std::clamp((ImGui::GetIO().MousePos.x - x0) / (x1 - x0), 0.0f, 1.0f);
        size_t i = size_t(std::lround(u * float(n - 1)));
        if (status && status->size() == n && ImGui::GetIO().MousePos.y > b.y)
            ImGui::SetTooltip("frame %zu: %s", i,
                              kStatusNames[std::min<unsigned>((*status)[i], 2)]);
        if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
            state.frame = uint32_t(i);
            state.playing = false;
        }
    }
}

// A slider over log10(value): ImGui 1.86's own logarithmic flag misbehaves with "%e" formats
// (its zero epsilon comes from the format's precision), and steps span 4 decades.
bool log_slider(const char* label, double* value, double lo, double hi) {
    float e = float(std::log10(std::clamp(*value, lo, hi)));
    char text[32];
    std::snprintf(text, sizeof text, "%.3e", *value); // shown as is (no conversion in it)
    if (!ImGui::SliderFloat(label, &e, float(std::log10(lo)), float(std::log10(hi)), text))
        return false;
    *value = std::clamp(std::pow(10.0, double(e)), lo, hi);
    return true;
}

void section_input(AppState& state) {
    const Sequence* s = state.sequence.get();
    if (s)
        ImGui::TextWrapped("%s: %zu vertices, %zu triangles, %zu frames", s->name.c_str(),
                           s->vertex_count, s->indices.size() / 3, s->frame_count);
    else
        ImGui::TextDisabled("nothing loaded");
    ImGui::SetNextItemWidth(-110);
    bool enter =
        ImGui::InputTextWithHint("##open", "OBJ folder or .glb/.gltf", state.open_path,
                                 sizeof state.open_path, ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    if ((ImGui::Button("Open") || enter) && state.open_path[0])
        state.load_requested = state.open_path;
    ImGui::SameLine();
    if (ImGui::Button("Sample")) state.load_requested = "--sample";
    ImGui::TextDisabled("or drop a folder / file onto the window");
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
    ImGui::SetNextItemWidth(-70);
    if (log_slider("step", &state.step, lo, hi)) state.encode_requested = true;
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
        char text[64];
        std::snprintf(text, sizeof text, "%s %zu/%zu", state.job.label.c_str(), state.job.done,
                      state.job.total);
        float f = state.job.total ? float(state.job.done) / float(state.job.total) : 0.0f;
        ImGui::ProgressBar(f, ImVec2(-1, 0), text);
    } else if (state.stream) {
        ImGui::TextDisabled("encoded in %.0f ms (mode %s)", state.stream->encode_seconds * 1e3,
                            state.mode == HDMC_MODE_BEST ? "best" : "paper");
    }
}

void section_readout(AppState& state) {
    const Sequence* s = state.sequence.get();
    const EncodedStream* st = state.stream.get();
    if (!s || !st) {
        ImGui::TextDisabled("waiting for the first stream");
        return;
    }
    const bool live = state.shown_valid && is_current(state, state.shown);
    if (!ImGui::BeginTable("readout", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp))
        return;
    const DecodedFrame& f = state.shown;
    if (live) {
        row("frame", "%u (%s), %u bytes", f.frame,
            kFrameTypeNames[std::min<unsigned>(f.info.type, 4)], f.info.payload_bytes);
        if (s->has_original) {
            row("frame RMS", "%.4g", f.rms);
            row("frame max error", "%.4g", f.max_error);
        }
        row("decode time", "%.2f ms (mean %.2f)", f.decode_ms, state.decode_ms_average);
        if (state.loss.active()) {
            ImGui::TableNextRow();
            ImGui::TableSetColumnIndex(0);
            ImGui::TextUnformatted("frame status");
            ImGui::TableSetColumnIndex(1);
            unsigned k = std::min<unsigned>(f.status, 2);
            ImGui::PushStyleColor(ImGuiCol_Text, kStatusColours[k]);
            ImGui::TextUnformatted(kStatusNames[k]);
            ImGui::PopStyleColor();
        }
    } else {
        row("frame", "%u (decoding)", state.frame);
    }
    const LossAnalysis* loss = current_loss(state);
    if (s->has_original) {
        if (loss)
            row("sequence RMS", "%.4g (no loss %.4g)%s", loss->rms, st->metrics.rms,
                loss->complete ? "" : " ...");
        else
            row("sequence RMS", "%.4g", st->metrics.rms);
        row("KG error", "%.4g %%", st->metrics.kg);
        row("PSNR", "%.2f dB", st->metrics.psnr);
    }
    row("stream size", "%s (%zu B)", human_bytes(double(st->bytes.size())).c_str(),
        st->bytes.size());
    row("bits/vertex/frame", "%.3f",
        hdmc_bits_per_vertex_frame(st->bytes.size(), s->vertex_count, s->frame_count));
    row("ratio", "%.1f : 1", double(s->raw_bytes) / double(std::max<size_t>(st->bytes.size(), 1)));
    row("stream", "%s, step %.3e", hdmc_structure_name(st->info.structure), st->info.step);
    ImGui::EndTable();
}

void status_legend() {
    for (int k = 0; k < 3; ++k) {
        if (k) ImGui::SameLine();
        ImGui::PushStyleColor(ImGuiCol_Text, kStatusColours[k]);
        ImGui::TextUnformatted(k == 0 ? "exact" : k == 1 ? "| concealed" : "| drifted");
        ImGui::PopStyleColor();
    }
    ImGui::SameLine();
    ImGui::TextDisabled("| tick: I/LTR");
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip(
            "Strip: the status of every frame of the damaged decode; white ticks mark\n"
            "the I and LTR frames. Grey line: RMS per frame without the loss.");
}

void section_plots(AppState& state) {
    const EncodedStream* st = state.stream.get();
    if (!st) return;
    ImGui::SetNextItemWidth(-1);
    char overlay[64];
    std::snprintf(overlay, sizeof overlay, "bits per frame (max %.0f)",
                  *std::max_element(st->frame_bits.begin(), st->frame_bits.end()));
    frame_plot(state, "##bits", st->frame_bits, overlay);
    const LossAnalysis* loss = current_loss(state);
    const bool original = state.sequence && state.sequence->has_original;
    if (loss && original) {
        // The damaged decode, with the undamaged one in grey under it and the status strip.
        std::snprintf(overlay, sizeof overlay, "RMS per frame, loss vs none (max %.3g)",
                      *std::max_element(loss->frame_rms.begin(), loss->frame_rms.end()));
        ImGui::SetNextItemWidth(-1);
        frame_plot(state, "##rms", loss->frame_rms, overlay, &st->frame_rms, &loss->status,
                   &st->frames);
        status_legend();
    } else if (loss) {
        ImGui::SetNextItemWidth(-1);
        frame_plot(state, "##rms", st->frame_bits, "frame status (no original: no RMS)", nullptr,
                   &loss->status, &st->frames);
        status_legend();
    } else if (original) {
        std::snprintf(overlay, sizeof overlay, "RMS per frame (max %.3g)",
                      *std::max_element(st->frame_rms.begin(), st->frame_rms.end()));
        ImGui::SetNextItemWidth(-1);
        frame_plot(state, "##rms", st->frame_rms, overlay);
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
    ImGui::Text("%u concealed, %u drifted: %zu of %zu frames damaged%s", a->concealed, a->drifted,
                damaged.size(), a->status.size(), a->complete ? "" : " ...");
    std::string list = format_frame_list(damaged);
    if (list.size() > 200) list = list.substr(0, 200) + " ...";
    if (!list.empty()) ImGui::TextWrapped("damaged: %s", list.c_str());
    if (state.sequence->has_original && state.stream)
        ImGui::Text("max error %.4g (no loss %.4g)", a->max_error, state.stream->metrics.max_error);
    if (!a->complete && state.loss_job.busy)
        ImGui::ProgressBar(
            state.loss_job.total ? float(state.loss_job.done) / float(state.loss_job.total) : 0.0f,
            ImVec2(-1, 0), "measuring");
}

void section_view(AppState& state) {
    int mode = int(state.view_mode);
    ImGui::RadioButton("decoded", &mode, int(ViewMode::Decoded));
    ImGui::SameLine();
    ImGui::RadioButton("original", &mode, int(ViewMode::Original));
    ImGui::SameLine();
    ImGui::RadioButton("side by side", &mode, int(ViewMode::SideBySide));
    state.view_mode = ViewMode(mode);
    ImGui::Checkbox("shaded", &state.shaded);
    ImGui::SameLine();
    ImGui::Checkbox("wireframe", &state.wireframe);
    ImGui::SameLine();
    ImGui::Checkbox("heat map", &state.heatmap);
    if (state.heatmap) {
        double hi = state.sequence ? state.sequence->diagonal * 0.1 : 1.0, lo = hi * 1e-6;
        double scale = state.heat_scale;
        ImGui::SetNextItemWidth(-110);
        if (log_slider("scale", &scale, lo, hi)) state.heat_scale = float(scale);
        ImGui::SameLine();
        if (ImGui::Button("Fit") && state.stream)
            state.heat_scale = float(std::max(state.stream->metrics.max_error, 1e-12));
        ImGui::Checkbox("fit scale to every new stream", &state.heat_auto);
    }
    if (ImGui::Button("Fit view (F)")) state.fit_requested = true;
}

} // namespace

void heat_color(float t, float rgb[3]) {
    static const float stops[5][3] = {{0.19f, 0.23f, 0.60f},
                                      {0.12f, 0.60f, 0.85f},
                                      {0.30f, 0.78f, 0.40f},
                                      {0.98f, 0.80f, 0.18f},
                                      {0.85f, 0.15f, 0.12f}};
    float x = std::clamp(t, 0.0f, 1.0f) * 4.0f;
    int i = std::min(int(x), 3);
    float u = x - float(i);
    for (int k = 0; k < 3; ++k)
        rgb[k] = stops[i][k] + (stops[i + 1][k] - stops[i][k]) * u;
}

void ui_panel(AppState& state) {
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(380, 0), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.88f);
    ImGui::Begin("hdmc-view");
    section_input(state);
    if (ImGui::CollapsingHeader("Playback", ImGuiTreeNodeFlags_DefaultOpen))
        section_playback(state);
    if (ImGui::CollapsingHeader("Encoding", ImGuiTreeNodeFlags_DefaultOpen))
        section_encoding(state);
    if (ImGui::CollapsingHeader("Loss", ImGuiTreeNodeFlags_DefaultOpen)) section_loss(state);
    if (ImGui::CollapsingHeader("Readout", ImGuiTreeNodeFlags_DefaultOpen)) section_readout(state);
    if (ImGui::CollapsingHeader("Plots", ImGuiTreeNodeFlags_DefaultOpen)) section_plots(state);
    if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) section_view(state);
    if (ImGui::CollapsingHeader("Controls")) {
        ImGui::TextWrapped(
            "Left drag: orbit. Right or middle drag, or Shift+left drag: pan. Wheel: zoom.\n"
            "Space: play/pause. Left/Right: previous/next frame. Home/End: first/last frame.\n"
            "F: fit view. W: wireframe. H: heat map. O: decoded / original / side by side.");
    }
    // The 3D view starts right of the panel unless the panel is moved away from the left edge.
    ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
    state.scene_left = pos.x < 40 ? pos.x + size.x : 0.0f;
    ImGui::End();
}

void ui_overlays(AppState& state) {
    ImGuiIO& io = ImGui::GetIO();
    if (!state.show_ui) state.scene_left = 0;
    const float left = state.scene_left, width = io.DisplaySize.x - left;
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    const ImU32 text = IM_COL32(235, 235, 235, 255), dim = IM_COL32(170, 170, 175, 255);

    if (!state.sequence && !state.job.busy) {
        const char* hint = "Drop a folder of OBJ frames or a .glb/.gltf file here, "
                           "or press Sample.";
        ImVec2 size = ImGui::CalcTextSize(hint);
        dl->AddText(ImVec2(left + (width - size.x) * 0.5f, io.DisplaySize.y * 0.5f), dim, hint);
    }
    if (state.job.busy && (!state.stream || !state.show_ui)) {
        char msg[96];
        std::snprintf(msg, sizeof msg, "%s %zu/%zu ...", state.job.label.c_str(), state.job.done,
                      state.job.total);
        ImVec2 size = ImGui::CalcTextSize(msg);
        dl->AddText(ImVec2(left + (width - size.x) * 0.5f, io.DisplaySize.y - 40), text, msg);
    }
    if (state.sequence && state.view_mode == ViewMode::SideBySide) {
        const float y = 12;
        ImVec2 s1 = ImGui::CalcTextSize("original"), s2 = ImGui::CalcTextSize("decoded");
        dl->AddText(ImVec2(left + width * 0.25f - s1.x * 0.5f, y), text, "original");
        dl->AddText(ImVec2(left + width * 0.75f - s2.x * 0.5f, y), text, "decoded");
        dl->AddLine(ImVec2(left + width * 0.5f, 0), ImVec2(left + width * 0.5f, io.DisplaySize.y),
                    IM_COL32(90, 90, 100, 255));
    }
    if (state.show_ui && state.loss.active() && state.shown_valid &&
        is_current(state, state.shown) && state.shown.status != HDMC_FRAME_EXACT) {
        // What the frame on screen is, over the 3D view (not in --no-ui images).
        char msg[96];
        std::snprintf(msg, sizeof msg, "frame %u %s", state.shown.frame,
                      state.shown.status == HDMC_FRAME_CONCEALED
                          ? "CONCEALED (its packet is lost)"
                          : "DRIFTED (decoded on a damaged reference)");
        ImVec2 size = ImGui::CalcTextSize(msg);
        ImVec2 p(left + (width - size.x) * 0.5f, 36);
        dl->AddRectFilled(ImVec2(p.x - 8, p.y - 4), ImVec2(p.x + size.x + 8, p.y + size.y + 4),
                          IM_COL32(20, 20, 24, 210), 4.0f);
        dl->AddText(p, kStatusColours[std::min<unsigned>(state.shown.status, 2)], msg);
    }
    if (state.heatmap && state.sequence) {
        // Legend: a horizontal bar in the bottom right with the scale at both ends.
        const float w = 260, h = 16, margin = 20;
        ImVec2 a(io.DisplaySize.x - w - margin, io.DisplaySize.y - h - margin - 18);
        dl->AddRectFilled(ImVec2(a.x - 10, a.y - 26), ImVec2(a.x + w + 10, a.y + h + 26),
                          IM_COL32(20, 20, 24, 200), 4.0f);
        const int pieces = 32;
        for (int i = 0; i < pieces; ++i) {
            float c0[3], c1[3];
            heat_color(float(i) / pieces, c0);
            heat_color(float(i + 1) / pieces, c1);
            ImU32 left = ImGui::ColorConvertFloat4ToU32(ImVec4(c0[0], c0[1], c0[2], 1));
            ImU32 right = ImGui::ColorConvertFloat4ToU32(ImVec4(c1[0], c1[1], c1[2], 1));
            dl->AddRectFilledMultiColor(ImVec2(a.x + w * i / pieces, a.y),
                                        ImVec2(a.x + w * (i + 1) / pieces, a.y + h), left, right,
                                        right, left);
        }
        dl->AddRect(a, ImVec2(a.x + w, a.y + h), IM_COL32(200, 200, 200, 255));
        dl->AddText(ImVec2(a.x, a.y - 20), text, "vertex error vs original");
        char label[32];
        dl->AddText(ImVec2(a.x, a.y + h + 3), text, "0");
        std::snprintf(label, sizeof label, "%.3g", state.heat_scale * 0.5);
        ImVec2 s = ImGui::CalcTextSize(label);
        dl->AddText(ImVec2(a.x + w * 0.5f - s.x * 0.5f, a.y + h + 3), text, label);
        std::snprintf(label, sizeof label, ">= %.3g", double(state.heat_scale));
        s = ImGui::CalcTextSize(label);
        dl->AddText(ImVec2(a.x + w - s.x, a.y + h + 3), text, label);
    }
    if (!state.error.empty()) {
        ImGui::SetNextWindowPos(ImVec2(left + width * 0.5f, io.DisplaySize.y * 0.3f),
                                ImGuiCond_Always, ImVec2(0.5f, 0.5f));
        ImGui::SetNextWindowSize(ImVec2(std::min(520.0f, width - 20), 0));
        ImGui::Begin("Cannot open", nullptr,
                     ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings |
                         ImGuiWindowFlags_NoResize);
        ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 140, 120, 255));
        ImGui::TextWrapped("%s", state.error.c_str());
        ImGui::PopStyleColor();
        if (ImGui::Button("Dismiss")) state.error.clear();
        ImGui::End();
    }
}

void ui_handle_input(AppState& state) {
    ImGuiIO& io = ImGui::GetIO();
    Camera& c = state.camera;
    if (!io.WantCaptureMouse) {
        const bool shift = io.KeyShift;
        const ImVec2 d = io.MouseDelta;
        if (io.MouseDown[ImGuiMouseButton_Left] && !shift) {
            c.yaw -= d.x * 0.008f;
            c.pitch = std::clamp(c.pitch + d.y * 0.008f, -1.55f, 1.55f);
        } else if (io.MouseDown[ImGuiMouseButton_Right] || io.MouseDown[ImGuiMouseButton_Middle] ||
                   (io.MouseDown[ImGuiMouseButton_Left] && shift)) {
            // Move the target in the view plane, by as much as the surface under the cursor.
            float scale =
                2.0f * c.distance * std::tan(c.fov_y * 0.5f) / std::max(io.DisplaySize.y, 1.0f);
            float right[3] = {std::cos(c.yaw), 0, -std::sin(c.yaw)};
            float up[3] = {-std::sin(c.pitch) * std::sin(c.yaw), std::cos(c.pitch),
                           -std::sin(c.pitch) * std::cos(c.yaw)};
            for (int k = 0; k < 3; ++k)
                c.target[k] += (-d.x * right[k] + d.y * up[k]) * scale;
        }
        if (io.MouseWheel != 0.0f)
            c.distance = std::clamp(c.distance * std::pow(0.88f, io.MouseWheel), c.radius * 0.05f,
                                    c.radius * 50.0f);
    }
    if (!io.WantCaptureKeyboard && state.sequence) {
        const uint32_t last = uint32_t(state.sequence->frame_count - 1);
        if (ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)) state.playing = !state.playing;
        if (ImGui::IsKeyPressed(GLFW_KEY_LEFT) && state.frame > 0) {
            --state.frame;
            state.playing = false;
        }
        if (ImGui::IsKeyPressed(GLFW_KEY_RIGHT) && state.frame < last) {
            ++state.frame;
            state.playing = false;
        }
        if (ImGui::IsKeyPressed(GLFW_KEY_HOME, false)) state.frame = 0;
        if (ImGui::IsKeyPressed(GLFW_KEY_END, false)) state.frame = last;
        if (ImGui::IsKeyPressed(GLFW_KEY_F, false)) state.fit_requested = true;
        if (ImGui::IsKeyPressed(GLFW_KEY_W, false)) state.wireframe = !state.wireframe;
        if (ImGui::IsKeyPressed(GLFW_KEY_H, false)) state.heatmap = !state.heatmap;
        if (ImGui::IsKeyPressed(GLFW_KEY_O, false))
            state.view_mode = ViewMode((int(state.view_mode) + 1) % 3);
    }
}

} // namespace hdmc::view
