// hdmc-view: what the parts of the interface share (ui.cpp: the controls panel, ui_readout.cpp:
// the readout panel, ui_overlay.cpp: drawing over the 3D view and the mouse and keys).
#pragma once

#include <string>
#include <vector>

#include <imgui.h>

#include "app_state.h"

namespace hdmc::view {

extern const char* const kStructureNames[5]; // by hdmc_structure value
extern const char* const kFrameTypeNames[5]; // by hdmc_frame_type value
extern const ImU32 kStatusColours[3];        // by hdmc_frame_status: exact, concealed, drifted
extern const char* const kStatusNames[3];

std::string human_bytes(double bytes); // "132.9 KiB"
// One row of a two-column table: label, then the formatted value.
void row(const char* label, const char* fmt, ...) IM_FMTARGS(2);
// Notes the last item's rectangle under name, in the panel being drawn (see UiLayout).
void record(AppState& state, const char* name);
// A slider over log10(value) between lo and hi; true when the user moved it.
bool log_slider(const char* label, double* value, double lo, double hi);
// A PlotLines of values with the current frame marked; clicking it seeks there. Optionally
// `under` (same length) is drawn in grey on the same scale (the clean decode under a loss), and
// `status` (hdmc_frame_status per frame) as a strip of colours below, with the I/LTR frames of
// `frames` ticked above it. Recorded under name.
void frame_plot(AppState& state, const char* label, const char* name,
                const std::vector<float>& values, const char* overlay,
                const std::vector<float>* under = nullptr,
                const std::vector<uint8_t>* status = nullptr,
                const std::vector<hdmc_frame_info>* frames = nullptr);

// "reading 400 OBJ files ..." or "encoding 12/400" (a job whose size is unknown has no count).
std::string job_text(const JobStatus& job);
// What the stream on screen is: "stored in the file", "re-encoded from the file's decoding",
// "re-encoded from the original", "encoded from the original".
const char* stream_origin(const Sequence& s, const EncodedStream& stream);
// What errors are measured against: "original" or "the file's decoding".
const char* error_reference(const Sequence& s);

// The readout panel's content: the figures of the stream and the frame, and the plots.
void readout_contents(AppState& state);

} // namespace hdmc::view
