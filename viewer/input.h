// hdmc-view: turning what the user opens (an OBJ-sequence folder, a glTF file, an HDMC stream,
// the built-in sample) into a Sequence. Runs on the encoder thread, so a slow folder never
// blocks the UI.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_state.h"

namespace hdmc::view {

// The argument that stands for the built-in sample (hdmc_generate_sample).
inline const char* kSampleSource = "--sample";

// A problem with the input, worded for the user in one line ("horse/: no .obj files").
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Reports progress (total 0: unknown); returns false to stop (then load_input throws
// InputError("cancelled")).
using LoadProgress = std::function<bool(const char* label, size_t done, size_t total)>;

// Loads source: a folder of OBJ frames, a .glb/.gltf file or a .hdmc stream (recognised by
// their first bytes, whatever the extension), or kSampleSource. original: an OBJ folder with
// the frames a stored stream was made from (RMS and heat map against it), or empty; refused for
// inputs that hold no stream. Throws InputError with a message naming the file when it cannot.
std::shared_ptr<Sequence> load_input(const std::string& source, const std::string& original,
                                     const LoadProgress& progress);

// Reads one animated primitive of a glTF file as a sequence (input_gltf.cpp; only in builds
// with hdmc_gltf). For an EXT_hdmc_morph_compression primitive the frames are its stream's
// and Sequence::stored is set (measured against original when not null). Throws InputError.
std::shared_ptr<Sequence> load_gltf(const std::string& path, const std::string& display_name,
                                    const Sequence* original);

// Reads a .hdmc stream as a sequence that plays it as stored (input_stream.cpp).
std::shared_ptr<Sequence> load_hdmc(const std::string& path, const std::string& display_name,
                                    const Sequence* original);

// Describes a stream read from a file for playback: header, per-frame types and bits, and,
// when original is not null, the error of decoded (frame_count x V x 3 floats, its decoding)
// against it. Throws InputError.
std::shared_ptr<EncodedStream> stored_stream(std::vector<unsigned char> bytes, const float* decoded,
                                             const Sequence* original, const std::string& name);

// Makes s play its stored stream: positions become original's frames when given (after the
// counts are checked), else the decoding (has_original false). Throws InputError.
void attach_stored(Sequence& s, std::vector<unsigned char> bytes, std::vector<float> decoded,
                   const Sequence* original, const std::string& name);

// Fills the derived fields of s (bounding boxes, centres, diagonal, raw_bytes) from positions
// and indices.
void finish_sequence(Sequence& s);

} // namespace hdmc::view
