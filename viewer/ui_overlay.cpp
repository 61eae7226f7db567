// hdmc-view: what is drawn over the 3D view (legend, labels, messages) and what the mouse and
// keys do there (see ui.h).

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <GLFW/glfw3.h> // key codes: ImGui 1.86 indexes io.KeysDown by the backend's codes
#include <imgui.h>

#include "app.h"
#include "ui.h"
#include "ui_widgets.h"

namespace hdmc::view {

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

namespace {

// A colour bar with its scale: 0, 1/4, 1/2, 3/4 and the top (">="), placed in the bottom right
// corner of the 3D view whose right edge is right.
void heat_legend(ImDrawList* dl, float right, float bottom, const char* title, const char* note,
                 float top_value, const char* unit) {
    const ImU32 text = IM_COL32(235, 235, 235, 255), dim = IM_COL32(175, 175, 180, 255);
    const float w = 300, h = 16, margin = 20;
    const ImVec2 a(right - w - margin - 10, bottom - h - margin - 22);
    dl->AddRectFilled(ImVec2(a.x - 10, a.y - 44), ImVec2(a.x + w + 14, a.y + h + 26),
                      IM_COL32(20, 20, 24, 210), 4.0f);
    const int pieces = 32;
    for (int i = 0; i < pieces; ++i) {
        float c0[3], c1[3];
        heat_color(float(i) / pieces, c0);
        heat_color(float(i + 1) / pieces, c1);
        ImU32 l = ImGui::ColorConvertFloat4ToU32(ImVec4(c0[0], c0[1], c0[2], 1));
        ImU32 r = ImGui::ColorConvertFloat4ToU32(ImVec4(c1[0], c1[1], c1[2], 1));
        dl->AddRectFilledMultiColor(ImVec2(a.x + w * i / pieces, a.y),
                                    ImVec2(a.x + w * (i + 1) / pieces, a.y + h), l, r, r, l);
    }
    dl->AddRect(a, ImVec2(a.x + w, a.y + h), IM_COL32(200, 200, 200, 255));
    dl->AddText(ImVec2(a.x, a.y - 40), text, title);
    dl->AddText(ImVec2(a.x, a.y - 21), dim, note);
    for (int k = 0; k <= 4; ++k) {
        char label[48];
        const double v = double(top_value) * k / 4.0;
        std::snprintf(label, sizeof label, "%s%.3g%s", k == 4 ? ">=" : "", v, unit);
        const ImVec2 s = ImGui::CalcTextSize(label);
        const float x = a.x + w * float(k) / 4.0f;
        dl->AddLine(ImVec2(x, a.y + h), ImVec2(x, a.y + h + 3), IM_COL32(200, 200, 200, 255));
        const float lx = std::clamp(x - s.x * 0.5f, a.x - 6, a.x + w + 8 - s.x);
        dl->AddText(ImVec2(lx, a.y + h + 4), text, label);
    }
}

} // namespace

void ui_overlays(AppState& state) {
    ImGuiIO& io = ImGui::GetIO();
    if (!state.show_ui) {
        state.scene_left = 0;
        state.scene_right = io.DisplaySize.x;
    }
    const float left = state.scene_left,
                width = std::min(state.scene_right, io.DisplaySize.x) - left;
    ImDrawList* dl = ImGui::GetBackgroundDrawList();
    const ImU32 text = IM_COL32(235, 235, 235, 255), dim = IM_COL32(170, 170, 175, 255);

    if (!state.sequence && !state.job.busy) {
        const char* hint = "Drop a folder of OBJ frames, a .glb/.gltf file or a .hdmc stream "
                           "here, or press Sample.";
        ImVec2 size = ImGui::CalcTextSize(hint);
        dl->AddText(ImVec2(left + (width - size.x) * 0.5f, io.DisplaySize.y * 0.5f), dim, hint);
    }
    if (state.job.busy && (!state.stream || !state.show_ui)) {
        const std::string msg = job_text(state.job);
        ImVec2 size = ImGui::CalcTextSize(msg.c_str());
        dl->AddText(ImVec2(left + (width - size.x) * 0.5f, io.DisplaySize.y - 40), text,
                    msg.c_str());
    }
    if (state.sequence && state.view_mode == ViewMode::SideBySide) {
        const float y = 12;
        const char* ref = state.sequence->has_original ? "original" : "file's decoding";
        ImVec2 s1 = ImGui::CalcTextSize(ref), s2 = ImGui::CalcTextSize("decoded");
        dl->AddText(ImVec2(left + width * 0.25f - s1.x * 0.5f, y), text, ref);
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
    if (state.heatmap && state.sequence && state.heat_kind == AppState::HeatKind::NormalAngle &&
        heat_measured(state)) {
        const Sequence& s = *state.sequence;
        const std::string title = std::string("normal angle vs ") +
                                  (s.normals_original ? "original" : "the file's decoding") +
                                  " (degrees)";
        char note[160];
        if (state.normal_heat_mode == AppState::HeatScale::Step)
            std::snprintf(note, sizeof note, "scale: default; normal stream step %.3g",
                          state.stream->normal_info.step);
        else if (state.normal_heat_mode == AppState::HeatScale::Auto)
            std::snprintf(note, sizeof note, "scale: auto (the stream's largest)");
        else
            std::snprintf(note, sizeof note, "scale: manual; largest %.3g deg",
                          state.stream->normal_max_degrees);
        heat_legend(dl, left + width, io.DisplaySize.y, title.c_str(), note,
                    state.normal_heat_scale, "\xc2\xb0"); // the degree sign, in UTF-8
    } else if (state.heatmap && state.sequence && state.heat_kind == AppState::HeatKind::Position &&
               state.stream && state.stream->measured) {
        const EncodedStream& st = *state.stream;
        std::string title = std::string("vertex error vs ") + error_reference(*state.sequence);
        std::string note;
        char buf[160];
        if (state.heat_mode == AppState::HeatScale::Step) {
            const double dz = st.options.mode == HDMC_MODE_BEST ? st.options.deadzone : 0.0;
            std::snprintf(buf, sizeof buf, "scale: (0.5 + %.2g) x step %.3g%s", dz, st.info.step,
                          st.deadzone_known || st.options.mode != HDMC_MODE_BEST
                              ? ""
                              : " (default deadzone)");
            note = buf;
        } else {
            note = state.heat_mode == AppState::HeatScale::Auto ? "scale: the stream's largest"
                                                                : "scale: manual";
        }
        heat_legend(dl, left + width, io.DisplaySize.y, title.c_str(), note.c_str(),
                    state.heat_scale, "");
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
        if (ImGui::IsKeyPressed(GLFW_KEY_F, false) || ImGui::IsKeyPressed(GLFW_KEY_R, false))
            state.fit_requested = state.reset_angles = true;
        if (ImGui::IsKeyPressed(GLFW_KEY_C, false)) {
            state.follow = !state.follow;
            state.fit_requested = true;
        }
        if (ImGui::IsKeyPressed(GLFW_KEY_W, false)) state.wireframe = !state.wireframe;
        if (ImGui::IsKeyPressed(GLFW_KEY_H, false)) state.heatmap = !state.heatmap;
        if (ImGui::IsKeyPressed(GLFW_KEY_N, false) && !state.sequence->normals.empty())
            state.heat_kind = state.heat_kind == AppState::HeatKind::Position
                                  ? AppState::HeatKind::NormalAngle
                                  : AppState::HeatKind::Position;
        if (ImGui::IsKeyPressed(GLFW_KEY_O, false))
            state.view_mode = ViewMode((int(state.view_mode) + 1) % 3);
    }
}

} // namespace hdmc::view
