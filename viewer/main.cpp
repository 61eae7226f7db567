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
#include "cli.h" // is_directory, write_file_atomic
#include "encoder_thread.h"
#include "input.h"
#include "options.h"
#include "ui.h"

using namespace hdmc::view;

namespace {

void glfw_error(int code, const char* description) {
    std::fprintf(stderr, "hdmc-view: GLFW error %d: %s\n", code, description);
}

// One input at a time; a stream dropped together with a folder of OBJ frames takes the folder
// as its original.
void on_drop(GLFWwindow* window, int count, const char** paths) {
    auto* state = static_cast<AppState*>(glfwGetWindowUserPointer(window));
    if (!state || count <= 0) return;
    state->load_requested = paths[0];
    state->load_original.clear();
    if (count == 2) {
        const bool dir0 = hdmc::cli::is_directory(paths[0]);
        const bool dir1 = hdmc::cli::is_directory(paths[1]);
        if (dir0 != dir1) {
            state->load_requested = dir0 ? paths[1] : paths[0];
            state->load_original = dir0 ? paths[0] : paths[1];
        }
    }
    std::snprintf(state->open_path, sizeof state->open_path, "%s", state->load_requested.c_str());
    std::snprintf(state->original_path, sizeof state->original_path, "%s",
                  state->load_original.c_str());
}

// Empty on success, else the error line. Encoded in memory, then written as the CLI writes its
// outputs (cli.h OutputFiles): no predictable temporary name, nothing left on failure.
std::string write_png(const std::string& path, int w, int h,
                      const std::vector<unsigned char>& rgb) {
    std::vector<unsigned char> png;
    auto append = [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<unsigned char>*>(context);
        out->insert(out->end(), static_cast<unsigned char*>(data),
                    static_cast<unsigned char*>(data) + size);
    };
    if (stbi_write_png_to_func(append, &png, w, h, 3, rgb.data(), w * 3) == 0)
        return path + ": cannot encode the PNG";
    try {
        hdmc::cli::write_file_atomic(path, png.data(), png.size());
    } catch (const hdmc::cli::Error& e) {
        return e.what();
    }
    return "";
}

// The window's back buffer (what the next swap shows), RGB, top row first.
std::vector<unsigned char> read_window(int w, int h) {
    std::vector<unsigned char> rows(size_t(w) * h * 3), out(rows.size());
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
    for (int y = 0; y < h; ++y)
        std::memcpy(&out[size_t(y) * w * 3], &rows[size_t(h - 1 - y) * w * 3], size_t(w) * 3);
    return out;
}

void json_rect(const UiRect& r) {
    std::printf("[%.1f, %.1f, %.1f, %.1f]", r.x0, r.y0, r.x1, r.y1);
}

// --json: where the panels and their items were on the last frame (UiLayout), and what played.
void print_json(const AppState& state, int frames_drawn) {
    const UiLayout& l = state.layout;
    std::printf("{\n  \"display\": [%.0f, %.0f],\n  \"frames_drawn\": %d,\n", l.display_w,
                l.display_h, frames_drawn);
    std::printf("  \"loaded\": %s,\n  \"frame\": %u,\n", state.sequence ? "true" : "false",
                state.frame);
    if (state.stream)
        std::printf("  \"stream\": {\"stored\": %s, \"measured\": %s, \"bytes\": %zu, "
                    "\"step\": %.9g, \"structure\": \"%s\"},\n",
                    state.stream->stored ? "true" : "false",
                    state.stream->measured ? "true" : "false", state.stream->bytes.size(),
                    state.stream->info.step, hdmc_structure_name(state.stream->info.structure));
    const Camera& c = state.camera;
    std::printf("  \"camera\": {\"follow\": %s, \"target\": [%.6g, %.6g, %.6g], "
                "\"distance\": %.6g},\n",
                state.follow ? "true" : "false", c.target[0], c.target[1], c.target[2], c.distance);
    std::printf("  \"heat_scale\": %.6g,\n", state.heat_scale);
    const bool normal_kind = state.heat_kind == AppState::HeatKind::NormalAngle;
    std::printf("  \"heatmap\": {\"shown\": %s, \"kind\": \"%s\", \"scale\": %.6g},\n",
                state.heatmap && heat_measured(state) ? "true" : "false",
                normal_kind ? "normal_angle" : "vertex_error",
                normal_kind ? state.normal_heat_scale : state.heat_scale);
    // The normal-angle heat map's figures: null when the input has no NORMAL targets.
    const EncodedStream* st = state.stream.get();
    if (state.sequence && !state.sequence->normals.empty() && st) {
        const DecodedFrame& f = state.shown;
        const bool frame = state.shown_valid && is_current(state, f) && !f.normal_error.empty();
        std::printf(
            "  \"normals\": {\"stream_bytes\": %zu, \"step\": %.9g, \"measured\": %s, "
            "\"reference\": \"%s\", \"mean_degrees\": %.6g, \"max_degrees\": %.6g, "
            "\"frame_max_degrees\": %.6g},\n",
            st->normal_bytes.size(), st->normal_info.step, st->normal_measured ? "true" : "false",
            state.sequence->normals_original ? "original" : "file's decoding",
            st->normal_mean_degrees, st->normal_max_degrees, frame ? f.normal_max_degrees : -1.0);
    } else {
        std::printf("  \"normals\": null,\n");
    }
    std::printf("  \"panels\": {");
    for (size_t i = 0; i < l.panels.size(); ++i) {
        std::printf("%s\n    \"%s\": {\"rect\": ", i ? "," : "", l.panels[i].rect.name.c_str());
        json_rect(l.panels[i].rect);
        std::printf(", \"scroll_max\": %.1f}", l.panels[i].scroll_max);
    }
    std::printf("\n  },\n  \"items\": {");
    for (size_t i = 0; i < l.items.size(); ++i) {
        std::printf("%s\n    \"%s\": {\"panel\": \"%s\", \"rect\": ", i ? "," : "",
                    l.items[i].name.c_str(), l.items[i].panel.c_str());
        json_rect(l.items[i]);
        std::printf("}");
    }
    std::printf("\n  }\n}\n");
}

} // namespace

int main(int argc, char** argv) {
    Options opt;
    if (int code = parse_options(argc, argv, opt)) return code < 0 ? 0 : code;
    if (opt.bench) return run_bench(opt);
    const bool headless = opt.headless();
    const bool timed_run = opt.frames > 0; // --frames: the interactive loop, for N frames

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
        state.load_original = opt.original;
        std::snprintf(state.original_path, sizeof state.original_path, "%s", opt.original.c_str());
        state.frame = uint32_t(opt.frame);
        if (opt.step_given) {
            state.step = opt.step;
            state.keep_step_on_load = true;
        }
        if (opt.normal_step > 0) {
            state.normal_step = opt.normal_step;
            state.keep_normal_step_on_load = true;
        }
        state.reencode_on_load = opt.step_given || opt.structure_given || opt.normal_step > 0;
        if (opt.normal_heatmap) state.heat_kind = AppState::HeatKind::NormalAngle;
        // --heat-scale and --heat-auto set the scale of the heat map asked for.
        AppState::HeatScale& heat_mode =
            opt.normal_heatmap ? state.normal_heat_mode : state.heat_mode;
        float& heat_scale = opt.normal_heatmap ? state.normal_heat_scale : state.heat_scale;
        if (opt.heat_scale > 0) {
            heat_mode = AppState::HeatScale::Manual;
            heat_scale = opt.heat_scale;
        } else if (opt.heat_auto) {
            heat_mode = AppState::HeatScale::Auto;
        }
        state.structure = opt.structure;
        state.mode = opt.mode;
        state.heatmap = opt.heatmap;
        state.wireframe = opt.wireframe;
        state.follow = opt.follow;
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
        int frames_drawn = 0; // --frames: frames drawn since the first stream was on screen
        while (!glfwWindowShouldClose(window) && !state.quit_requested) {
            if (headless || timed_run)
                glfwPollEvents();
            else if (state.playing || state.job.busy || !state.shown_valid)
                glfwPollEvents();
            else
                glfwWaitEventsTimeout(0.1); // idle: do not spin a core

            auto now = std::chrono::steady_clock::now();
            double dt = std::chrono::duration<double>(now - clock).count();
            clock = now;
            app_update(state, workers, renderer, dt);
            if (timed_run) {
                if (!state.error.empty()) {
                    std::fprintf(stderr, "hdmc-view: error: %s\n", state.error.c_str());
                    exit_code = 1;
                    break;
                }
                if (std::chrono::duration<double>(now - started).count() > 600) {
                    std::fprintf(stderr, "hdmc-view: error: timed out waiting for the input\n");
                    exit_code = 1;
                    break;
                }
            }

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

            note_drawn_frame(state);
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
                const std::string error = write_png(opt.screenshot, w, h, pixels);
                if (!error.empty()) {
                    std::fprintf(stderr, "hdmc-view: error: %s\n", error.c_str());
                    exit_code = 1;
                }
                if (opt.json) print_json(state, ready_frames);
                break;
            }
            if (timed_run) {
                // Counted from the first frame that shows a decoded stream: the frames before it
                // (the panel with nothing loaded, then loading) run through the same loop.
                if (state.stream && state.shown_valid) ++frames_drawn;
                if (frames_drawn >= opt.frames) {
                    const std::string error =
                        opt.screenshot.empty() ? ""
                                               : write_png(opt.screenshot, w, h, read_window(w, h));
                    if (!error.empty()) {
                        std::fprintf(stderr, "hdmc-view: error: %s\n", error.c_str());
                        exit_code = 1;
                    }
                    if (opt.json) print_json(state, frames_drawn);
                    break;
                }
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
