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
// the frames a stored stream was made from (RMS and heat map against it), or for a glTF input
// the glTF file it was compressed from (then also the normals' original), or empty; refused
// for inputs that hold no stream. Throws InputError with a message naming the file when it
// cannot.
std::shared_ptr<Sequence> load_input(const std::string& source, const std::string& original,
                                     const LoadProgress& progress);

// Reads one animated primitive of a glTF file as a sequence (input_gltf.cpp; only in builds
// with hdmc_gltf), with its NORMAL targets as Sequence::normals. For an
// EXT_hdmc_morph_compression primitive the frames are its stream's and Sequence::stored is set
// (with the NORMAL stream, if any), measured against original when not null, or against the
// same primitive of the glTF file original_gltf (frame k = base + target k - 1, vertices
// matched with gltf::match_vertices), which gives the normals' original too. Throws InputError.
std::shared_ptr<Sequence> load_gltf(const std::string& path, const std::string& display_name,
                                    const Sequence* original,
                                    const std::string& original_gltf = "");

// The angle in degrees between the normals of a and b, vertex by vertex (vertex_count * 3
// each), as `hdmc encode` and `hdmc eval` measure it (gltf::degrees_between), into degrees
// (vertex_count, 0 where either has no length; may be null). Adds the angles to sum, raises
// max, returns how many were measured. Builds without hdmc_gltf have no input with normals.
size_t normal_angles(const float* a, const float* b, size_t vertex_count, float* degrees,
                     double& sum, double& max);

// Measures decoded normals (frame_count x V x 3) against reference into stream's normal_*
// fields (normal_measured set).
void measure_normals(EncodedStream& stream, const float* reference, const float* decoded,
                     size_t vertex_count, size_t frame_count);

// Gives s, after attach_stored, the file's NORMAL stream: normals become original's (same
// counts, checked) when given, else the stream's decoding (normals_original false), and the
// stored stream is measured against original when given. Throws InputError.
void attach_stored_normals(Sequence& s, std::vector<unsigned char> bytes,
                           std::vector<float> decoded, const std::vector<float>* original,
                           const std::string& name);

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
