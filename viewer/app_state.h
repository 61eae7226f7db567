// hdmc-view: the one struct that holds the viewer's state, and the plain data it is made of.
//
// Following the Dear ImGui examples, the UI reads and writes this struct and nothing else; the
// main loop (main.cpp) turns the requests it leaves here (load this, re-encode at that step)
// into work for the background threads, and moves their results back in. Nothing here owns a
// GL object or a thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hdmc.h"

namespace hdmc::view {

struct EncodedStream;

// A dynamic mesh as loaded: frame-major positions and one triangle list. Immutable once loaded,
// shared (read-only) by the UI, the encoder thread and the decoder thread.
struct Sequence {
    std::string name; // what the title bar and the readout show
    size_t vertex_count = 0, frame_count = 0;
    std::vector<float> positions; // frame_count * vertex_count * 3
    std::vector<uint32_t> indices;
    // What `positions` are: the original (OBJ frames, plain glTF targets, the sample, or the
    // --original folder of a stored stream), or, when false, the stored stream's own decoding.
    bool has_original = true;
    // The stream the file holds (.hdmc, or a glTF primitive with EXT_hdmc_morph_compression):
    // what plays first, as stored. Null for inputs that hold no stream.
    std::shared_ptr<const EncodedStream> stored;
    std::string original_source; // the --original folder, when one was given
    float bbox_min[3] = {0, 0, 0}, bbox_max[3] = {0, 0, 0}; // over every frame
    double diagonal = 1.0;
    std::vector<float> centres; // frame_count * 3: each frame's bounding-box centre
    float frame_radius = 0;     // largest half-diagonal of one frame's bounding box
    size_t raw_bytes = 0;       // float32 positions + uint32 indices: what the ratio refers to
    // NORMAL as the file shows it (base + target delta, not normalised), frame-major like
    // positions; empty when the input has no NORMAL targets (glTF only). What it is mirrors
    // `positions`: the original's (plain targets, or an --original glTF), or, when
    // normals_original is false, the stored NORMAL stream's decoding.
    std::vector<float> normals;
    bool normals_original = true;
    double normal_step = 1.0 / 128; // of re-encodes here: the stored stream's, else hdmc encode's

    const float* frame(size_t f) const { return positions.data() + f * vertex_count * 3; }
};

// One HDMC stream of the original with everything measured while it was made. Immutable once
// published; the decoder thread decodes frames from `bytes` as playback advances.
struct EncodedStream {
    uint64_t generation = 0; // increases with every new stream
    bool stored = false;     // read from the file (Sequence::stored), not encoded here
    // frame_rms, frame_max_error, metrics and the decoder's vertex errors are measured against
    // Sequence::positions; false for a stored stream without an original (nothing to compare).
    bool measured = true;
    bool deadzone_known = true; // false when stored: the stream does not record the deadzone
    std::vector<unsigned char> bytes;
    // Added to every decoded frame: for a glTF delta stream the file's base minus the stream's
    // frame 0 (its frames are base-relative); empty for every other stream.
    std::vector<float> offset;
    hdmc_encode_options options{};
    hdmc_stream_info info{};
    std::vector<hdmc_frame_info> frames;
    std::vector<float> frame_bits;      // payload bits per frame (plot)
    std::vector<float> frame_rms;       // RMS vertex error per frame vs the original (plot)
    std::vector<float> frame_max_error; // max vertex error per frame
    hdmc_error_metrics metrics{};       // whole sequence
    double encode_seconds = 0;
    // The NORMAL stream that plays with it when the sequence has normals: the file's (stored),
    // or Sequence::normals coded here at Sequence::normal_step with the same options. Empty
    // otherwise. Its angular error (gltf::degrees_between of the decoded normals against
    // Sequence::normals, over every frame and vertex) is known when normal_measured: false for
    // a stored stream whose normals have no original.
    std::vector<unsigned char> normal_bytes;
    hdmc_stream_info normal_info{};
    bool normal_measured = false;
    double normal_mean_degrees = 0, normal_max_degrees = 0;
    std::vector<float> frame_max_degrees; // per frame (plot)
};

// Loss simulation: frames whose packets the decoder is told are lost (the stream bytes stay as
// they are; hdmc_decoder_options.lost_frames marks them) and how it conceals them.
struct LossSettings {
    uint64_t id = 0;              // changes with every edit; frames carry the id they used
    std::vector<uint32_t> frames; // display indices, sorted, unique, < frame_count
    hdmc_concealment concealment = HDMC_CONCEAL_REPEAT;
    bool active() const { return !frames.empty(); }
};

// The damaged decode of a whole stream under one LossSettings, measured frame by frame on the
// loss thread (loss_thread.h). Published in pieces while it runs (complete = false), so the
// plot fills in from the left.
struct LossAnalysis {
    uint64_t generation = 0; // of the stream
    uint64_t loss_id = 0;    // of the LossSettings
    bool complete = false;
    int result = HDMC_OK;                // of hdmc_decoder_create_with_options
    size_t decoded = 0;                  // frames measured so far (display order from 0)
    std::vector<uint8_t> status;         // hdmc_frame_status per frame (predicted until decoded)
    std::vector<float> frame_rms;        // RMS vertex error vs the original (0 until decoded)
    std::vector<float> frame_max_error;  // max vertex error vs the original
    double rms = 0;                      // over the decoded frames: sqrt(mean of frame_rms^2)
    double max_error = 0;                // largest vertex error over the decoded frames
    uint32_t concealed = 0, drifted = 0; // frames with that status (final once complete)
    hdmc_damage_info damage{};
};

// A frame as the decoder thread hands it over.
struct DecodedFrame {
    uint64_t generation = 0;
    uint64_t loss_id = 0;                        // LossSettings::id the decoder was created with
    hdmc_frame_status status = HDMC_FRAME_EXACT; // hdmc_decoder_frame_status after decoding
    uint32_t frame = 0;
    int result = HDMC_OK;
    std::vector<float> positions;    // vertex_count * 3
    std::vector<float> vertex_error; // Euclidean error per vertex vs the original
    double rms = 0, max_error = 0;   // of this frame
    // With a NORMAL stream: the angle (degrees) of each vertex's decoded normal against
    // Sequence::normals (empty unless the stream's normal_measured), and its mean and max.
    std::vector<float> normal_error;
    double normal_mean_degrees = 0, normal_max_degrees = 0;
    double decode_ms = 0;    // time inside hdmc_decoder_decode_frame
    bool sequential = false; // the decoder's previous frame was frame - 1 (playback)
    hdmc_frame_info info{};  // hdmc_decoder_frame_info after decoding
};

enum class ViewMode { Decoded, Original, SideBySide };

// Where the UI put things on the last frame, in ImGui units (pixels at scale 1): the panels'
// windows and the items a user must be able to see. The interactive --frames test prints it
// (--json) and checks that every item lies inside its panel and each panel inside the window.
struct UiRect {
    std::string name;
    std::string panel; // the window the item is in ("controls", "readout"); empty for a panel
    float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
struct UiPanel {
    UiRect rect;
    float scroll_max = 0; // > 0: the content is taller than the panel (it scrolls)
};
struct UiLayout {
    float display_w = 0, display_h = 0;
    std::vector<UiPanel> panels; // drawn this frame
    std::vector<UiRect> items;   // recorded this frame, in drawing order
    std::string drawing;         // the panel being drawn (set by ui_panel)
    float top[2] = {-1, -1};     // each panel's top edge on the last frame (-1: never drawn)
};

struct Camera {
    float target[3] = {0, 0, 0};
    float yaw = 0.6f, pitch = 0.35f; // radians
    float distance = 3.0f;
    float fov_y = 0.7f;        // radians
    float radius = 1.0f;       // of the fitted bounding sphere: scales pan and zoom
    float scene_radius = 1.0f; // of the whole sequence's bounding box: sets the clipping planes
};

// Work the background encoder is doing (written by the main loop from EncoderThread::status).
struct JobStatus {
    bool busy = false;
    std::string label; // "reading", "encoding"
    size_t done = 0, total = 0;
};

struct AppState {
    // Input.
    std::string source; // path, or "--sample"
    std::shared_ptr<const Sequence> sequence;
    std::string error; // shown in the window until dismissed

    // The stream being played and the frame on screen.
    std::shared_ptr<const EncodedStream> stream;
    DecodedFrame shown; // positions on screen (generation 0: nothing yet)
    bool shown_valid = false;

    // Timing readout. Playback: decode times of the frames shown in the last second that the
    // decoder reached from the frame before (seconds since start, ms); a seek (any other frame)
    // costs its reference chain and is shown apart. App: frames drawn in the last second.
    std::vector<std::pair<double, double>> playback_decodes;
    double seek_ms = -1; // the last seek's decode time (-1: none yet)
    uint32_t seek_frame = 0;
    std::vector<double> drawn_times;
    double clock = 0; // seconds since the start, as of the last app_update

    // Playback.
    uint32_t frame = 0; // frame being shown or asked for
    bool playing = true;
    bool loop = true;
    float fps = 30.0f; // frames of the sequence per second at speed 1
    float speed = 1.0f;
    double frame_clock = 0; // fractional frames accumulated since the last advance

    // Encoding parameters; the UI sets encode_requested when one changes.
    double step = 0.001;
    hdmc_structure structure = HDMC_STRUCTURE_IBP;
    hdmc_mode mode = HDMC_MODE_BEST;
    int b_frames = 1;
    int ltr_period = 8;
    double normal_step = 1.0 / 128; // of the normals re-encoded here (sequences with normals)
    bool encode_requested = false;
    JobStatus job;

    // Loss simulation (the "Loss" section). Changing it re-creates the decoder over the same
    // stream and re-measures the damaged decode; no re-encode.
    LossSettings loss;
    bool loss_changed = false; // set by the UI after editing `loss` (the main loop bumps id)
    char loss_text[256] = {0}; // text field: "10, 20-22"
    std::string loss_message;  // parse problems of loss_text, shown under the field
    std::shared_ptr<const LossAnalysis> loss_analysis; // of the current stream and loss.id
    JobStatus loss_job;

    // Views.
    ViewMode view_mode = ViewMode::Decoded;
    bool shaded = true;
    bool wireframe = false;
    bool heatmap = false;
    // Step: (0.5 + deadzone) x the stream's step, the quantizer's bound on one coordinate's
    // error; Auto: each new stream's largest error; Manual: the slider's value.
    enum class HeatScale { Step, Auto, Manual } heat_mode = HeatScale::Step;
    float heat_scale = 0.001f; // error shown as the hottest colour
    // What the heat map shows: the vertex error, or (sequences with normals) the angle of the
    // decoded normals, on its own scale in degrees: Step stands for the default 0 ... 5 degrees,
    // Auto for each new stream's largest angle.
    enum class HeatKind { Position, NormalAngle } heat_kind = HeatKind::Position;
    HeatScale normal_heat_mode = HeatScale::Step;
    float normal_heat_scale = 5.0f;
    HeatKind uploaded_heat_kind = HeatKind::Position; // errors in the renderer's decoded slot
    bool show_ui = true; // headless --no-ui hides the panels (the legend stays)
    Camera camera;
    bool fit_requested = true;
    bool reset_angles = true;  // with it: the default orientation too (reset view, new input)
    bool follow = false;       // the camera's target moves with the centre of the frame on screen
    uint32_t follow_frame = 0; // the frame whose centre the target last followed
    uint32_t original_uploaded = UINT32_MAX; // frame in the renderer's original slot

    // Requests to the main loop.
    std::string load_requested; // a path or "--sample"; empty when none
    std::string load_original;  // with it: the --original folder ("" for none)
    char open_path[1024] = {0}; // text fields of the Open box
    char original_path[1024] = {0};
    bool use_stored_requested = false; // back to the file's own stream (after a re-encode)
    bool reencode_on_load = false;     // --step or --structure given: re-encode a stored stream
    bool quit_requested = false;
    bool keep_step_on_load = false;        // --step given: the first load keeps it
    bool keep_normal_step_on_load = false; // --normal-step given: the first load keeps it

    // Window.
    int framebuffer_width = 1280, framebuffer_height = 800;
    float scene_left = 0;     // ImGui x where the 3D view starts (right of the controls)
    float scene_right = 1e9f; // ImGui x where it ends (left of the readout)
    UiLayout layout;
};

} // namespace hdmc::view
