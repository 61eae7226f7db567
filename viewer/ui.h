// hdmc-view: the Dear ImGui interface. It reads and writes AppState only; the requests it
// leaves there (load, re-encode, fit) are carried out by app_update.
#pragma once

#include "app_state.h"

namespace hdmc::view {

// The control panel: input, playback, encoding, readout, plots, view options.
void ui_panel(AppState& state);
// Drawn over the 3D view even without the panel: heat-map legend, side-by-side labels,
// error message, progress, and the drop hint.
void ui_overlays(AppState& state);
// Camera and keyboard shortcuts, when ImGui does not want the mouse / keyboard.
void ui_handle_input(AppState& state);

// Heat-map colour of t in [0, 1] (the table shaders/mesh.frag uses), as RGB in [0, 1].
void heat_color(float t, float rgb[3]);

} // namespace hdmc::view
