// hdmc-view: the command line (options.cpp) and what --bench does without a window (bench.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hdmc.h"

namespace hdmc::view {

struct Options {
    std::string input, original, screenshot, view = "decoded";
    int frame = 0;
    int frames = 0; // --frames N: run the interactive loop N frames after loading, then exit
    double step = 0;
    bool step_given = false;
    hdmc_structure structure = HDMC_STRUCTURE_IBP;
    bool structure_given = false;
    hdmc_mode mode = HDMC_MODE_BEST;
    bool heatmap = false, wireframe = false, no_ui = false, bench = false, json = false;
    bool follow = false, heat_auto = false;
    bool normal_heatmap = false; // --normal-heatmap: the heat map shows the normals' angle
    double normal_step = 0;      // --normal-step (0: not given)
    float heat_scale = 0;        // 0: the default scale (step units)
    std::vector<uint32_t> drop_frames;
    hdmc_concealment conceal = HDMC_CONCEAL_REPEAT;
    int width = 1280, height = 800;
    bool headless() const { return !screenshot.empty() && frames == 0; }
};

// Parses argv into o. Returns 0 to go on, -1 after --help (exit 0), otherwise the exit code
// (after printing a one-line message).
int parse_options(int argc, char** argv, Options& o);

// --bench: times a re-encode and the per-frame playback decode on this thread and prints them.
// Returns the process exit code.
int run_bench(const Options& o);

} // namespace hdmc::view
