// hdmc-view: turning what the user opens (an OBJ-sequence folder, a glTF file, the built-in
// sample) into a Sequence. Runs on the encoder thread, so a slow folder never blocks the UI.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "app_state.h"

namespace hdmc::view {

// The argument that stands for the built-in sample (hdmc_generate_sample).
inline const char* kSampleSource = "--sample";

// A problem with the input, worded for the user ("horse/: no .obj files").
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Reports progress; returns false to stop (then load_input throws InputError("cancelled")).
using LoadProgress = std::function<bool(const char* label, size_t done, size_t total)>;

// Loads source (a folder of OBJ frames, a .glb/.gltf file, or kSampleSource).
// Throws InputError with a message naming the file when it cannot.
std::shared_ptr<Sequence> load_input(const std::string& source, const LoadProgress& progress);

// Reads one animated primitive of a glTF file as a sequence (input_gltf.cpp; only in builds
// with hdmc_gltf). Throws InputError.
std::shared_ptr<Sequence> load_gltf(const std::string& path, const std::string& display_name);

// Fills the derived fields of s (bounding box, diagonal, raw_bytes) from positions and indices.
void finish_sequence(Sequence& s);

} // namespace hdmc::view
