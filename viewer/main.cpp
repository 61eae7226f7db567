// hdmc-view: plays a dynamic mesh while decoding its HDMC stream in real time, with the
// quantizer step on a slider and the error against the original on screen.
//
// The shape of Dear ImGui's example_glfw_opengl3: set up GLFW, the window and its context,
// then ImGui and its two backends; loop (poll, new frame, UI, render, swap); shut down in
// reverse. With --screenshot the same loop runs in a hidden window, renders into an off-screen
// framebuffer, and writes one PNG once the asked-for frame has been decoded.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "gl.h" // before GLFW, which must not pull in a GL header of its own
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>
#include <stb_image_write.h>

#include "app.h"
#include "encoder_thread.h"
#include "input.h"
#include "ui.h"

using namespace hdmc::view;

namespace {

const char* kUsage =
    "usage: hdmc-view [FOLDER | FILE.glb | FILE.gltf | --sample] [options]\n"
    "\n"
    "Plays a dynamic mesh (a folder of OBJ frames, a glTF file, or the built-in sample),\n"
    "decoding its HDMC stream frame by frame; the step slider re-encodes it live.\n"
    "\n"
    "options:\n"
    "  --sample              open the built-in sample (a twisting, waving tube)\n"
    "  --step S              quantizer step (default: bounding-box diagonal / 1000)\n"
    "  --structure NAME      ibp (default), ipp, ltr, hmocc, base\n"
    "  --mode NAME           best (default) or paper\n"
    "  --frame N             frame to show first (0-based)\n"
    "  --heatmap             per-vertex error heat map\n"
    "  --heat-scale E        error shown as the hottest colour (default: the stream's max)\n"
    "  --wireframe           wireframe overlay\n"
    "  --view MODE           decoded (default), original, side-by-side\n"
    "  --size WxH            window / screenshot size (default 1280x800)\n"
    "  --screenshot OUT.png  headless: render frame N once, write OUT.png and exit\n"
    "  --no-ui               hide the control panel (the heat-map legend stays)\n"
    "  --drop-frames LIST    simulate losing these frames' packets, e.g. 10,20-22 (the decoder\n"
    "                        conceals them; later frames that reference them drift)\n"
    "  --conceal MODE        concealment of dropped frames: repeat (default), extrapolate\n"
    "  --bench               no window: time re-encoding and per-frame decoding, print, exit\n"
    "  --help                show this help\n";

struct Options {
    std::string input, screenshot, view = "decoded";
    int frame = 0;
    double step = 0;
    bool step_given = false;
    hdmc_structure structure = HDMC_STRUCTURE_IBP;
    hdmc_mode mode = HDMC_MODE_BEST;
    bool heatmap = false, wireframe = false, no_ui = false, bench = false;
    float heat_scale = 0; // 0: fit to the stream
    std::vector<uint32_t> drop_frames;
    hdmc_concealment conceal = HDMC_CONCEAL_REPEAT;
    int width = 1280, height = 800;
};

// Parses argv into o. Returns 0 to go on, otherwise the exit code (after printing).
int parse(int argc, char** argv, Options& o) {
    auto fail = [](const std::string& what) {
        std::fprintf(stderr, "hdmc-view: error: %s (see hdmc-view --help)\n", what.c_str());
        return 2;
    };
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto value = [&](const char* name) -> const char* {
            if (i + 1 >= argc) return nullptr;
            (void)name;
            return argv[++i];
        };
        auto number = [&](const char* text, double& out) {
            char* end = nullptr;
            out = std::strtod(text, &end);
            return end != text && *end == 0;
        };
        if (a == "--help" || a == "-h") {
            std::fputs(kUsage, stdout);
            return -1;
        } else if (a == "--sample") {
            o.input = kSampleSource;
        } else if (a == "--heatmap") {
            o.heatmap = true;
        } else if (a == "--wireframe") {
            o.wireframe = true;
        } else if (a == "--no-ui") {
            o.no_ui = true;
        } else if (a == "--bench") {
            o.bench = true;
        } else if (a == "--screenshot" || a == "--frame" || a == "--step" || a == "--size" ||
                   a == "--structure" || a == "--mode" || a == "--view" || a == "--heat-scale" ||
                   a == "--drop-frames" || a == "--conceal") {
            const char* v = value(a.c_str());
            if (!v) return fail(a + " needs a value");
            double x = 0;
            if (a == "--screenshot") {
                o.screenshot = v;
            } else if (a == "--frame") {
                if (!number(v, x) || x < 0 || x != double(int(x)))
                    return fail("bad --frame " + std::string(v));
                o.frame = int(x);
            } else if (a == "--step") {
                if (!number(v, x) || !(x > 0)) return fail("bad --step " + std::string(v));
                o.step = x;
                o.step_given = true;
            } else if (a == "--heat-scale") {
                if (!number(v, x) || !(x > 0)) return fail("bad --heat-scale " + std::string(v));
                o.heat_scale = float(x);
            } else if (a == "--size") {
                int w = 0, h = 0;
                char tail = 0;
                if (std::sscanf(v, "%dx%d%c", &w, &h, &tail) != 2 || w < 64 || h < 64 || w > 8192 ||
                    h > 8192)
                    return fail("bad --size " + std::string(v) + " (WxH, 64..8192)");
                o.width = w;
                o.height = h;
            } else if (a == "--structure") {
                std::string s = v;
                if (s == "ipp")
                    o.structure = HDMC_STRUCTURE_IPP;
                else if (s == "ibp")
                    o.structure = HDMC_STRUCTURE_IBP;
                else if (s == "ltr")
                    o.structure = HDMC_STRUCTURE_LTR;
                else if (s == "hmocc")
                    o.structure = HDMC_STRUCTURE_HMOCC;
                else if (s == "base")
                    o.structure = HDMC_STRUCTURE_BASE;
                else
                    return fail("unknown --structure " + s);
            } else if (a == "--mode") {
                std::string s = v;
                if (s == "paper")
                    o.mode = HDMC_MODE_PAPER;
                else if (s == "best")
                    o.mode = HDMC_MODE_BEST;
                else
                    return fail("unknown --mode " + s);
            } else if (a == "--drop-frames") {
                std::string error;
                if (!parse_frame_list(v, o.drop_frames, error))
                    return fail("bad --drop-frames: " + error);
            } else if (a == "--conceal") {
                std::string m = v;
                if (m == "repeat")
                    o.conceal = HDMC_CONCEAL_REPEAT;
                else if (m == "extrapolate")
                    o.conceal = HDMC_CONCEAL_EXTRAPOLATE;
                else
                    return fail("unknown --conceal " + m + " (repeat, extrapolate)");
            } else if (a == "--view") {
                o.view = v;
                if (o.view != "decoded" && o.view != "original" && o.view != "side-by-side")
                    return fail("unknown --view " + o.view);
            }
        } else if (a.size() > 1 && a[0] == '-' && a != "-") {
            return fail("unknown option " + a);
        } else if (o.input.empty()) {
            o.input = a;
        } else {
            return fail("more than one input");
        }
    }
    if (!o.screenshot.empty() && o.input.empty()) return fail("--screenshot needs an input");
    if (o.bench && o.input.empty()) return fail("--bench needs an input");
    return 0;
}

void glfw_error(int code, const char* description) {
    std::fprintf(stderr, "hdmc-view: GLFW error %d: %s\n", code, description);
}

void on_drop(GLFWwindow* window, int count, const char** paths) {
    auto* state = static_cast<AppState*>(glfwGetWindowUserPointer(window));
    if (state && count > 0) state->load_requested = paths[0]; // one sequence at a time
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// --bench: what the viewer does after a slider move (encode_sequence: hdmc_encode plus the
// readout's metrics) and during playback (hdmc_decoder_decode_frame of consecutive frames),
// timed on this thread. Best of 3 encodes; every frame decoded 3 times over.
int run_bench(const Options& o) {
    std::shared_ptr<Sequence> seq;
    auto t0 = std::chrono::steady_clock::now();
    try {
        seq = load_input(o.input, [](const char*, size_t, size_t) { return true; });
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hdmc-view: error: %s\n", e.what());
        return 1;
    }
    const double load_s = seconds_since(t0);
    AppState state;
    state.step = o.step_given ? o.step : default_step(*seq);
    state.structure = o.structure;
    state.mode = o.mode;
    hdmc_encode_options options = encode_options(state);
    double best_encode = 1e30;
    std::shared_ptr<EncodedStream> stream;
    for (int i = 0; i < 3; ++i) {
        std::string error;
        auto t = std::chrono::steady_clock::now();
        stream = encode_sequence(*seq, options, nullptr, nullptr, error);
        if (!stream) {
            std::fprintf(stderr, "hdmc-view: error: %s\n", error.c_str());
            return 1;
        }
        best_encode = std::min(best_encode, seconds_since(t));
    }
    hdmc_decoder* decoder = nullptr;
    if (hdmc_decoder_create(&decoder, stream->bytes.data(), stream->bytes.size()) != HDMC_OK) {
        std::fprintf(stderr, "hdmc-view: error: the stream does not decode\n");
        return 1;
    }
    std::vector<float> frame(seq->vertex_count * 3);
    double total = 0, worst = 0;
    size_t decoded = 0;
    for (int pass = 0; pass < 3; ++pass)
        for (uint32_t f = 0; f < seq->frame_count; ++f) {
            auto t = std::chrono::steady_clock::now();
            int r = hdmc_decoder_decode_frame(decoder, f, frame.data(), frame.size());
            double ms = seconds_since(t) * 1e3;
            if (r != HDMC_OK) {
                std::fprintf(stderr, "hdmc-view: error: frame %u: %s\n", f, hdmc_result_message(r));
                hdmc_decoder_destroy(decoder);
                return 1;
            }
            total += ms;
            worst = std::max(worst, ms);
            ++decoded;
        }
    hdmc_decoder_destroy(decoder);
    const double mean = total / double(decoded);
    std::printf("%s: %zu frames x %zu vertices, loaded in %.2f s\n", seq->name.c_str(),
                seq->frame_count, seq->vertex_count, load_s);
    std::printf(
        "re-encode (step %.4g, %s, %s mode): %.0f ms (best of 3), %zu bytes, %.3f bpvf\n",
        state.step, hdmc_structure_name(o.structure), o.mode == HDMC_MODE_BEST ? "best" : "paper",
        best_encode * 1e3, stream->bytes.size(),
        hdmc_bits_per_vertex_frame(stream->bytes.size(), seq->vertex_count, seq->frame_count));
    std::printf("playback decode: %.3f ms per frame (max %.3f), %.0f frames/s on one core\n", mean,
                worst, 1e3 / mean);
    return 0;
}

bool write_png(const std::string& path, int w, int h, const std::vector<unsigned char>& rgb) {
    return stbi_write_png(path.c_str(), w, h, 3, rgb.data(), w * 3) != 0;
}

} // namespace

int main(int argc, char** argv) {
    Options opt;
    if (int code = parse(argc, argv, opt)) return code < 0 ? 0 : code;
    if (opt.bench) return run_bench(opt);
    const bool headless = !opt.screenshot.empty();

    // 1. GLFW, window, context.
    glfwSetErrorCallback(glfw_error);
    if (!glfwInit()) {
        std::fprintf(stderr, "hdmc-view: error: cannot initialise GLFW (no display?)\n");
        return 1;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_SAMPLES,
                   headless ? 0 : 4); // headless draws into its own multisampled target
    if (headless) glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    GLFWwindow* window = glfwCreateWindow(opt.width, opt.height, "hdmc-view", nullptr, nullptr);
    if (!window) {
        std::fprintf(stderr, "hdmc-view: error: cannot create an OpenGL 3.3 core window\n");
        glfwTerminate();
        return 1;
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(headless ? 0 : 1);
    std::string gl_error;
    if (!gl_check_context(gl_error)) {
        std::fprintf(stderr, "hdmc-view: error: %s\n", gl_error.c_str());
        glfwDestroyWindow(window);
        glfwTerminate();
        return 1;
    }

    // 2. Dear ImGui and its backends.
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr; // a fixed layout; no imgui.ini in the user's folder
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");

    Renderer renderer;
    int exit_code = 0;
    if (!renderer.init(gl_error)) {
        std::fprintf(stderr, "hdmc-view: error: %s\n", gl_error.c_str());
        exit_code = 1;
    }

    // 3. The loop.
    if (exit_code == 0) {
        AppState state;
        Workers workers;
        glfwSetWindowUserPointer(window, &state);
        glfwSetDropCallback(window, on_drop);
        state.load_requested = opt.input;
        state.frame = uint32_t(opt.frame);
        if (opt.step_given) {
            state.step = opt.step;
            state.keep_step_on_load = true;
        }
        state.structure = opt.structure;
        state.mode = opt.mode;
        state.heatmap = opt.heatmap;
        state.wireframe = opt.wireframe;
        state.show_ui = !opt.no_ui;
        state.view_mode = opt.view == "original"       ? ViewMode::Original
                          : opt.view == "side-by-side" ? ViewMode::SideBySide
                                                       : ViewMode::Decoded;
        if (headless) state.playing = false;
        state.loss.frames = opt.drop_frames;
        state.loss.concealment = opt.conceal;
        state.loss.id = opt.drop_frames.empty() ? 0 : 1;
        std::snprintf(state.loss_text, sizeof state.loss_text, "%s",
                      format_frame_list(opt.drop_frames).c_str());

        auto clock = std::chrono::steady_clock::now();
        const auto started = clock;
        int ready_frames = 0; // headless: loop iterations with the asked-for frame on screen
        while (!glfwWindowShouldClose(window) && !state.quit_requested) {
            if (headless)
                glfwPollEvents();
            else if (state.playing || state.job.busy || !state.shown_valid)
                glfwPollEvents();
            else
                glfwWaitEventsTimeout(0.1); // idle: do not spin a core

            auto now = std::chrono::steady_clock::now();
            double dt = std::chrono::duration<double>(now - clock).count();
            clock = now;
            app_update(state, workers, renderer, dt);
            if (opt.heat_scale > 0) state.heat_scale = opt.heat_scale;

            if (headless) {
                if (!state.error.empty()) {
                    std::fprintf(stderr, "hdmc-view: error: %s\n", state.error.c_str());
                    exit_code = 1;
                    break;
                }
                if (state.sequence && opt.frame >= int(state.sequence->frame_count)) {
                    std::fprintf(stderr, "hdmc-view: error: --frame %d, but %s has frames 0..%zu\n",
                                 opt.frame, opt.input.c_str(), state.sequence->frame_count - 1);
                    exit_code = 1;
                    break;
                }
                if (state.sequence && !opt.drop_frames.empty() &&
                    opt.drop_frames.back() >= state.sequence->frame_count) {
                    std::fprintf(
                        stderr, "hdmc-view: error: --drop-frames %u, but %s has frames 0..%zu\n",
                        opt.drop_frames.back(), opt.input.c_str(), state.sequence->frame_count - 1);
                    exit_code = 1;
                    break;
                }
                if (std::chrono::duration<double>(now - started).count() > 600) {
                    std::fprintf(stderr, "hdmc-view: error: timed out waiting for frame %d\n",
                                 opt.frame);
                    exit_code = 1;
                    break;
                }
                // With a loss, also the whole damaged decode measured (the plot and the strip).
                const LossAnalysis* loss = current_loss(state);
                bool ready = state.stream && !state.job.busy && state.shown_valid &&
                             is_current(state, state.shown) &&
                             int(state.shown.frame) == opt.frame &&
                             (!state.loss.active() || (loss && loss->complete));
                if (!ready) {
                    std::this_thread::sleep_for(std::chrono::milliseconds(2));
                    continue;
                }
            }

            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            if (headless) { // a hidden window's size is whatever the X server says; use ours
                io.DisplaySize = ImVec2(float(opt.width), float(opt.height));
                io.DisplayFramebufferScale = ImVec2(1, 1);
            }
            ImGui::NewFrame();
            {
                if (!headless) ui_handle_input(state);
                if (state.show_ui) ui_panel(state);
                ui_overlays(state);
            }
            ImGui::Render();

            int w = opt.width, h = opt.height;
            if (headless) {
                if (!renderer.begin_offscreen(w, h, gl_error)) {
                    std::fprintf(stderr, "hdmc-view: error: %s\n", gl_error.c_str());
                    exit_code = 1;
                    break;
                }
            } else {
                glfwGetFramebufferSize(window, &w, &h);
            }
            state.framebuffer_width = w;
            state.framebuffer_height = h;
            const float scale = io.DisplaySize.x > 0 ? float(w) / io.DisplaySize.x : 1.0f;
            app_draw_scene(state, renderer, w, h, scale);
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

            if (headless) {
                // ImGui sizes auto-fit windows over its first frames: capture the third.
                if (++ready_frames < 3) continue;
                std::vector<unsigned char> pixels = renderer.read_offscreen();
                if (!write_png(opt.screenshot, w, h, pixels)) {
                    std::fprintf(stderr, "hdmc-view: error: cannot write %s\n",
                                 opt.screenshot.c_str());
                    exit_code = 1;
                }
                break;
            }
            glfwSwapBuffers(window);
        }
        glfwSetDropCallback(window, nullptr);
        glfwSetWindowUserPointer(window, nullptr);
    } // workers join here, before the context goes away

    // 4. Shut down in reverse.
    renderer.shutdown();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    return exit_code;
}
