// hdmc-view: the main loop's work between the UI and the threads — it turns the requests the UI
// leaves in AppState into jobs, moves finished results back in, advances playback, and keeps
// the renderer's meshes in step with the frame on screen.
#pragma once

#include "app_state.h"
#include "decoder_thread.h"
#include "encoder_thread.h"
#include "loss_thread.h"
#include "renderer.h"

namespace hdmc::view {

struct Workers {
    EncoderThread encoder;
    DecoderThread decoder;
    LossThread loss;
};

// True when f was decoded from the current stream under the current loss settings.
bool is_current(const AppState& state, const DecodedFrame& f);

// The loss analysis of the current stream and loss settings, or null (none asked, or not yet).
const LossAnalysis* current_loss(const AppState& state);

// Parses a frame list: indices and ranges separated by commas or spaces ("10, 20-22 30").
// Fills frames sorted and unique. Returns false and sets error on a malformed item.
bool parse_frame_list(const std::string& text, std::vector<uint32_t>& frames, std::string& error);
// The inverse: "10, 20-22, 30".
std::string format_frame_list(const std::vector<uint32_t>& frames);

// The options of the next encode, from the UI's step and structure.
hdmc_encode_options encode_options(const AppState& state);

// Step slider range for a sequence: a logarithmic span around its default step.
double default_step(const Sequence& s);
void step_range(const Sequence& s, double& lo, double& hi);

// One iteration's work; dt is the wall time since the previous call, in seconds.
void app_update(AppState& state, Workers& workers, Renderer& renderer, double dt);

// Draws the 3D view of the current state into a framebuffer of width x height pixels, in the
// part right of state.scene_left; scale is framebuffer pixels per ImGui unit.
void app_draw_scene(const AppState& state, Renderer& renderer, int width, int height, float scale);

// Points the camera at the bounding box of one frame of the sequence.
void fit_camera(Camera& camera, const Sequence& s, uint32_t frame);

} // namespace hdmc::view
