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

// A PlotLines of values with the current frame marked; clicking it seeks there.
void frame_plot(AppState& state, const char* label, const std::vector<float>& values,
                const char* overlay) {
    if (values.empty()) return;
    float lo = *std::min_element(values.begin(), values.end());
    float hi = *std::max_element(values.begin(), values.end());
    if (hi <= lo) hi = lo + 1e-12f;
    ImGui::PlotLines(label, values.data(), int(values.size()), 0, overlay, 0.0f, hi * 1.08f,
                     ImVec2(0, 70));
    ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    // PlotLines puts its frame at the item's left; its width is the item width.
    float width = ImGui::CalcItemWidth();
    ImVec2 pad = ImGui::GetStyle().FramePadding;
    float x0 = a.x + pad.x, x1 = a.x + width - pad.x;
    const size_t n = values.size();
    float t = n > 1 ? float(state.frame) / float(n - 1) : 0.5f;
    float x = x0 + t * (x1 - x0);
    ImGui::GetWindowDrawList()->AddLine(ImVec2(x, a.y + pad.y), ImVec2(x, b.y - pad.y),
                                        IM_COL32(255, 90, 60, 255), 2.0f);
    if (ImGui::IsMouseHoveringRect(ImVec2(x0, a.y), ImVec2(x1, b.y)) &&
        ImGui::IsMouseDown(ImGuiMouseButton_Left) && n > 1) {
        float u = (ImGui::GetIO().MousePos.x - x0) / (x1 - x0);
        state.frame = uint32_t(std::lround(std::clamp(u, 0.0f, 1.0f) * float(n - 1)));
        state.playing = false;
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
    bool enter = ImGui::InputTextWithHint("##open", "OBJ folder or .glb/.gltf", state.open_path,
                                          sizeof state.open_path,
                                          ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::SameLine();
    if ((ImGui::Button("Open") || enter) && state.open_path[0]) state.load_requested = state.open_path;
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
        ImGui::TextDisabled("encoded in %.0f ms (mode paper)", state.stream->encode_seconds * 1e3);
    }
}

void section_readout(AppState& state) {
    const Sequence* s = state.sequence.get();
    const EncodedStream* st = state.stream.get();
    if (!s || !st) {
        ImGui::TextDisabled("waiting for the first stream");
        return;
    }
    const bool live = state.shown_valid && state.shown.generation == st->generation;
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
    } else {
        row("frame", "%u (decoding)", state.frame);
    }
    if (s->has_original) {
        row("sequence RMS", "%.4g", st->metrics.rms);
        row("KG error", "%.4g %%", st->metrics.kg);
        row("PSNR", "%.2f dB", st->metrics.psnr);
    }
    row("stream size", "%s (%zu B)", human_bytes(double(st->bytes.size())).c_str(),
        st->bytes.size());
    row("bits/vertex/frame", "%.3f",
        hdmc_bits_per_vertex_frame(st->bytes.size(), s->vertex_count, s->frame_count));
    row("ratio", "%.1f : 1", double(s->raw_bytes) / double(std::max<size_t>(st->bytes.size(), 1)));
    row("stream", "%s, step %.3e", kStructureNames[std::min<unsigned>(st->info.structure, 4)],
        st->info.step);
    ImGui::EndTable();
}

void section_plots(AppState& state) {
    const EncodedStream* st = state.stream.get();
    if (!st) return;
    ImGui::SetNextItemWidth(-1);
    char overlay[64];
    std::snprintf(overlay, sizeof overlay, "bits per frame (max %.0f)",
                  *std::max_element(st->frame_bits.begin(), st->frame_bits.end()));
    frame_plot(state, "##bits", st->frame_bits, overlay);
    if (state.sequence && state.sequence->has_original) {
        std::snprintf(overlay, sizeof overlay, "RMS per frame (max %.3g)",
                      *std::max_element(st->frame_rms.begin(), st->frame_rms.end()));
        ImGui::SetNextItemWidth(-1);
        frame_plot(state, "##rms", st->frame_rms, overlay);
    }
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
    for (int k = 0; k < 3; ++k) rgb[k] = stops[i][k] + (stops[i + 1][k] - stops[i][k]) * u;
}

void ui_panel(AppState& state) {
    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(380, 0), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.88f);
    ImGui::Begin("hdmc-view");
    section_input(state);
    if (ImGui::CollapsingHeader("Playback", ImGuiTreeNodeFlags_DefaultOpen)) section_playback(state);
    if (ImGui::CollapsingHeader("Encoding", ImGuiTreeNodeFlags_DefaultOpen)) section_encoding(state);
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
            float scale = 2.0f * c.distance * std::tan(c.fov_y * 0.5f) /
                          std::max(io.DisplaySize.y, 1.0f);
            float right[3] = {std::cos(c.yaw), 0, -std::sin(c.yaw)};
            float up[3] = {-std::sin(c.pitch) * std::sin(c.yaw), std::cos(c.pitch),
                           -std::sin(c.pitch) * std::cos(c.yaw)};
            for (int k = 0; k < 3; ++k) c.target[k] += (-d.x * right[k] + d.y * up[k]) * scale;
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
