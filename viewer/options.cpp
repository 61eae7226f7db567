// hdmc-view: the command line (see options.h).

#include "options.h"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "app.h" // parse_frame_list
#include "input.h"

namespace hdmc::view {

namespace {

const char* kUsage =
    "usage: hdmc-view [INPUT | --sample] [options]\n"
    "\n"
    "Plays a dynamic mesh, decoding its HDMC stream frame by frame. INPUT is a folder of OBJ\n"
    "frames, a .glb/.gltf file (the extension may be missing) or a .hdmc stream (what\n"
    "`hdmc encode` writes). A stream stored in the file (.hdmc, or glTF with\n"
    "EXT_hdmc_morph_compression) plays as stored; the step slider re-encodes.\n"
    "\n"
    "options:\n"
    "  --sample              open the built-in sample (a twisting, waving tube)\n"
    "  --original DIR|FILE   the OBJ frames a stored stream was made from, or for a glTF\n"
    "                        input the glTF file it was compressed from (also the normals'\n"
    "                        original): RMS, angles and heat maps against it\n"
    "  --step S              quantizer step (default: the stored stream's, else bounding-box\n"
    "                        diagonal / 1000); a given step re-encodes a stored stream\n"
    "  --normal-step S       quantizer step of the normals re-encoded here (default: the stored\n"
    "                        NORMAL stream's, else 1/128, as hdmc encode); re-encodes\n"
    "  --structure NAME      ibp (default), ipp, ltr, hmocc, base\n"
    "  --mode NAME           best (default) or paper\n"
    "  --frame N             frame to show first (0-based)\n"
    "  --follow              the camera follows the mesh's centre (default: fitted to the\n"
    "                        bounding box of all frames)\n"
    "  --heatmap             per-vertex error heat map\n"
    "  --heat-scale E        error shown as the hottest colour (default: (0.5 + deadzone) x step)\n"
    "  --heat-auto           heat-map scale: each stream's largest error\n"
    "  --normal-heatmap      (files with NORMAL targets) the heat map shows the angle of the\n"
    "                        decoded normals, in degrees (default scale 0 ... 5; --heat-scale\n"
    "                        and --heat-auto then set its scale)\n"
    "  --wireframe           wireframe overlay\n"
    "  --view MODE           decoded (default), original, side-by-side\n"
    "  --size WxH            window / screenshot size (default 1280x800)\n"
    "  --screenshot OUT.png  headless: render frame N once, write OUT.png and exit\n"
    "  --frames N            run the interactive window for N frames after the input has\n"
    "                        loaded, then exit (with --screenshot: write the window's last frame)\n"
    "  --json                on exit after --screenshot or --frames: print the panel's layout\n"
    "  --no-ui               hide the control panel (the heat-map legend stays)\n"
    "  --drop-frames LIST    simulate losing these frames' packets, e.g. 10,20-22 (the decoder\n"
    "                        conceals them; later frames that reference them drift)\n"
    "  --conceal MODE        concealment of dropped frames: repeat (default), extrapolate\n"
    "  --bench               no window: time re-encoding and per-frame decoding, print, exit\n"
    "  --help                show this help\n"
    "\n"
    "keys: Space play/pause, Left/Right step a frame, Home/End, R or F reset view, C follow the\n"
    "centre, H heat map, N its kind (vertex error / normal angle), W wireframe, O decoded /\n"
    "original / side by side\n";

bool number(const char* text, double& out) {
    char* end = nullptr;
    out = std::strtod(text, &end);
    return end != text && *end == 0;
}

} // namespace

int parse_options(int argc, char** argv, Options& o) {
    auto fail = [](const std::string& what) {
        std::fprintf(stderr, "hdmc-view: error: %s (see hdmc-view --help)\n", what.c_str());
        return 2;
    };
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::fputs(kUsage, stdout);
            return -1;
        } else if (a == "--sample") {
            if (!o.input.empty()) return fail("more than one input");
            o.input = kSampleSource;
        } else if (a == "--heatmap") {
            o.heatmap = true;
        } else if (a == "--heat-auto") {
            o.heat_auto = true;
        } else if (a == "--normal-heatmap") {
            o.normal_heatmap = o.heatmap = true;
        } else if (a == "--wireframe") {
            o.wireframe = true;
        } else if (a == "--no-ui") {
            o.no_ui = true;
        } else if (a == "--bench") {
            o.bench = true;
        } else if (a == "--json") {
            o.json = true;
        } else if (a == "--follow") {
            o.follow = true;
        } else if (a == "--screenshot" || a == "--frame" || a == "--step" || a == "--size" ||
                   a == "--structure" || a == "--mode" || a == "--view" || a == "--heat-scale" ||
                   a == "--drop-frames" || a == "--conceal" || a == "--frames" ||
                   a == "--original" || a == "--normal-step") {
            if (i + 1 >= argc) return fail(a + " needs a value");
            const char* v = argv[++i];
            double x = 0;
            if (a == "--screenshot") {
                o.screenshot = v;
            } else if (a == "--original") {
                o.original = v;
            } else if (a == "--frame" || a == "--frames") {
                if (!number(v, x) || x < 0 || x > 1e9 || x != double(int(x)))
                    return fail("bad " + a + " " + std::string(v));
                (a == "--frame" ? o.frame : o.frames) = int(x);
                if (a == "--frames" && x < 1) return fail("--frames must be >= 1");
            } else if (a == "--step") {
                // The range that fits the data is checked once it is loaded (check_step).
                if (!number(v, x) || !(x > 0)) return fail("bad --step " + std::string(v));
                o.step = x;
                o.step_given = true;
            } else if (a == "--normal-step") {
                if (!number(v, x) || !(x > 1e-7 && x <= 1))
                    return fail("bad --normal-step " + std::string(v) + " (in (1e-7, 1])");
                o.normal_step = x;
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
                o.structure_given = true;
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
    if (!o.screenshot.empty() && o.input.empty() && o.frames == 0)
        return fail("--screenshot needs an input");
    if (o.bench && o.input.empty()) return fail("--bench needs an input");
    if (!o.original.empty() && o.input.empty()) return fail("--original needs an input");
    if (o.heat_auto && o.heat_scale > 0)
        return fail("--heat-auto and --heat-scale exclude each other");
    return 0;
}

} // namespace hdmc::view
