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

// Step slider range for a sequence: a logarithmic span around its default step (and its
// stored stream's step).
double default_step(const Sequence& s);
void step_range(const Sequence& s, double& lo, double& hi);

// (0.5 + deadzone) x step: the quantizer's bound on one coordinate's error, the heat map's
// default scale (the deadzone of paper mode is 0; a stored stream's is taken as the default).
double heat_step_scale(const EncodedStream& stream);

// The normal-angle heat map's default scale: 0 ... 5 degrees (hdmc encode's default normal
// step errs by 0.26 mean and 0.85 at most on Blender exports, so its errors show in the colder
// half and a dropped or damaged normal stands out).
constexpr float kNormalHeatDegrees = 5.0f;

// True when the heat map of state.heat_kind has something to show: the stream is measured
// against a reference (the original, or the file's decoding), for normals a NORMAL one.
bool heat_measured(const AppState& state);

// Notes that a frame is being drawn at state.clock (for the frames-per-second readout).
void note_drawn_frame(AppState& state);

// One iteration's work; dt is the wall time since the previous call, in seconds.
void app_update(AppState& state, Workers& workers, Renderer& renderer, double dt);

// Draws the 3D view of the current state into a framebuffer of width x height pixels, in the
// part right of state.scene_left; scale is framebuffer pixels per ImGui unit.
void app_draw_scene(const AppState& state, Renderer& renderer, int width, int height, float scale);

// Points the camera at the bounding box of every frame of the sequence, fitted to a view of
// aspect (width / height); with follow, at the centre of frame, as close as the largest frame
// still fits. reset_angles: also the default orientation (a long path across the screen).
void fit_camera(Camera& camera, const Sequence& s, bool follow, uint32_t frame, float aspect,
                bool reset_angles);

} // namespace hdmc::view
