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
        ImVec2 a(left + width - w - margin, io.DisplaySize.y - h - margin - 18);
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
