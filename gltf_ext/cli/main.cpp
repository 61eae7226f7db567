// hdmc: the command-line tool of libhdmc.

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "cli.h"
#include "commands.h"
#include "files.h"

using namespace hdmc::cli;

namespace {

struct Command {
    const char* name;
    int (*run)(int, char**);
    const char* summary;
};

const Command kCommands[] = {
    {"sample", cmd_sample, "write the built-in sample (a twisting, waving tube) as OBJ frames"},
    {"encode", cmd_encode, "compress an OBJ sequence into an .hdmc stream"},
    {"decode", cmd_decode, "decompress an .hdmc stream into OBJ frames"},
    {"info", cmd_info, "describe an .hdmc stream"},
    {"eval", cmd_eval, "measure RMS, max, KG and bpvf of a decoded sequence"},
    {"rd", cmd_rd, "rate-distortion curves and BD table of several structures"},
    {"bench", cmd_bench, "encode/decode throughput and decoder memory"},
    {"simulate-loss", cmd_simulate_loss,
     "drop or corrupt packets, conceal, and measure the damage"},
    {"bd", cmd_bd, "Bjontegaard deltas between rate-quality curves from a CSV (any codecs)"},
    {"convert", cmd_convert,
     "turn an OBJ sequence into a mesh-cache glTF (morph targets, compressed)"},
    {"compare-iframe", cmd_compare_iframe, "I-frame bytes and RMS: HDMC intra coding vs Draco"},
    {"conformance", cmd_conformance,
     "check a decoder's output against the conformance suite (tests/conformance)"},
};

// The first positional argument: every command's (first) input, named when an error has no
// better name (out of memory).
std::string first_input(int argc, char** argv) {
    for (int i = 0; i < argc; ++i)
        if (argv[i][0] != '-') return argv[i];
    return "";
}

// Every message goes out as one line: names, URIs and JSON text from a crafted input could carry
// newlines or terminal escapes, and some (a long number nlohmann echoes) run to megabytes.
void print_error(const char* command, const std::string& what) {
    std::fprintf(stderr, "hdmc %s: error: %s\n", command, hdmc::files::one_line(what).c_str());
}

void print_help() {
    std::printf("usage: hdmc COMMAND [options]   (hdmc COMMAND --help for details)\n\n"
                "HDMC: hybrid compression of dynamic 3D meshes (Kwak & Bajic).\n\ncommands:\n");
    for (const Command& c : kCommands)
        std::printf("  %-10s %s\n", c.name, c.summary);
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
        !std::strcmp(argv[1], "help")) {
        print_help();
        return argc < 2 ? 2 : 0;
    }
    for (const Command& c : kCommands) {
        if (std::strcmp(argv[1], c.name) != 0) continue;
        try {
            int rc = c.run(argc - 2, argv + 2);
            if (rc == 0) flush_progress_log();
            return rc;
        } catch (const Error& e) {
            print_error(c.name, e.what());
            return e.code;
        } catch (const std::bad_alloc&) {
            std::string in = first_input(argc - 2, argv + 2);
            print_error(c.name, (in.empty() ? "" : in + ": ") + "out of memory");
            return 1;
        } catch (const std::exception& e) {
            print_error(c.name, e.what());
            return 1;
        }
    }
    std::fprintf(stderr, "hdmc: error: unknown command %s (see hdmc --help)\n",
                 hdmc::files::quoted(argv[1]).c_str());
    return 2;
}
