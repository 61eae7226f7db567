// hdmc-view: widgets and tables the panels share (see ui_widgets.h).

#include "ui_widgets.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace hdmc::view {

const char* const kStructureNames[5] = {"ipp", "ibp", "ltr", "hmocc", "base"};
const char* const kFrameTypeNames[5] = {"I", "P", "B", "LTR", "STR"};
const ImU32 kStatusColours[3] = {IM_COL32(70, 150, 90, 255),   // exact
                                 IM_COL32(235, 70, 55, 255),   // concealed
                                 IM_COL32(245, 165, 40, 255)}; // drifted
const char* const kStatusNames[3] = {"exact", "concealed", "drifted"};

std::string job_text(const JobStatus& job) {
    char text[160];
    if (job.total == 0)
        std::snprintf(text, sizeof text, "%s ...", job.label.c_str());
    else
        std::snprintf(text, sizeof text, "%s %zu/%zu", job.label.c_str(), job.done, job.total);
    return text;
}

const char* stream_origin(const Sequence& s, const EncodedStream& stream) {
    if (stream.stored) return "stored in the file";
    if (!s.stored) return "encoded from the original";
    return s.has_original ? "re-encoded from the original" : "re-encoded from the file's decoding";
}

const char* error_reference(const Sequence& s) {
    return s.has_original ? "original" : "the file's decoding";
}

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

void record(AppState& state, const char* name) {
    ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    state.layout.items.push_back(UiRect{name, state.layout.drawing, a.x, a.y, b.x, b.y});
}

// ImGui 1.86's own logarithmic flag misbehaves with "%e" formats (its zero epsilon comes from the
// format's precision), and steps span 4 decades.
bool log_slider(const char* label, double* value, double lo, double hi) {
    float e = float(std::log10(std::clamp(*value, lo, hi)));
    char text[32];
    std::snprintf(text, sizeof text, "%.3e", *value); // shown as is (no conversion in it)
    if (!ImGui::SliderFloat(label, &e, float(std::log10(lo)), float(std::log10(hi)), text))
        return false;
    *value = std::clamp(std::pow(10.0, double(e)), lo, hi);
    return true;
}

void frame_plot(AppState& state, const char* label, const char* name,
                const std::vector<float>& values, const char* overlay,
                const std::vector<float>* under, const std::vector<uint8_t>* status,
                const std::vector<hdmc_frame_info>* frames) {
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
    state.layout.items.push_back(UiRect{name, state.layout.drawing, a.x, a.y, b.x, bottom});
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

} // namespace hdmc::view
