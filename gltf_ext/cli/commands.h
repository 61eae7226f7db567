// The hdmc subcommands. Each takes the arguments after its name and returns the exit code;
// data errors are thrown as cli::Error and reported by main.
#pragma once

namespace hdmc::cli {

int cmd_sample(int argc, char** argv);
int cmd_encode(int argc, char** argv);
int cmd_decode(int argc, char** argv);
int cmd_info(int argc, char** argv);
int cmd_eval(int argc, char** argv);
int cmd_rd(int argc, char** argv);
int cmd_bench(int argc, char** argv);
int cmd_simulate_loss(int argc, char** argv); // cmd_loss.cpp
int cmd_bd(int argc, char** argv);            // in cmd_peers.cpp
int cmd_conformance(int argc, char** argv);   // cmd_conformance.cpp

// glTF inputs of encode/decode/info (EXT_hdmc_morph_compression), in cmd_gltf.cpp.
int cmd_encode_gltf(int argc, char** argv);
int cmd_decode_gltf(int argc, char** argv);
int cmd_info_gltf(int argc, char** argv);
int cmd_convert(int argc, char** argv);
int cmd_compare_iframe(int argc, char** argv);

} // namespace hdmc::cli
