// hdmc_gltf: EXT_hdmc_morph_compression for glTF 2.0
// (gltf_ext/EXT_hdmc_morph_compression/README.md).
//
// The glTF layer of hdmc: reads .glb/.gltf files (tinygltf), compresses the POSITION morph
// targets of every triangle primitive into one HDMC stream per primitive, decodes them back,
// converts OBJ sequences into mesh-cache glTF files, and compares the I frame with Draco.
// libhdmc (hdmc.h) never sees JSON; this layer never draws anything.
//
// Conventions
// - Every function that reads a file treats it as untrusted: a problem throws gltf::Error whose
//   message names the object ("meshes[2].primitives[0].targets[5]: accessor 17 out of range").
// - Functions that produce a file return its bytes; the caller writes them (atomically) so a
//   failed run leaves no output behind.
// - Positions are float, frame-major, vertex-major: data[(frame * V + vertex) * 3 + axis].
//   Morph targets are deltas (glTF's convention): position of target t = base + targets[t].
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "hdmc.h"

namespace hdmc::gltf {

// The extension's name, as it appears in extensionsUsed and on primitives.
extern const char* const kExtensionName;

// A problem with the input or the request. what() is one line naming the file and the object.
struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// What one conversion may cost. Every count read from a file (accessors, targets, stream headers)
// is checked against these before anything is allocated for it, so a hostile file costs at most
// the budget, whatever it claims.
struct Limits {
    size_t max_memory = size_t(1) << 30; // bytes of decoded data one call may hold (0: no limit)
    int max_json_depth = 128;            // nesting of JSON arrays and objects
    // Buffer and image URIs name files inside the input file's folder only (no absolute path, no
    // "..", no symlink out of it); true lifts that rule, for trusted input.
    bool allow_outside_folder = false;
};

// ------------------------------------------------------------------------------------------------
// Reading (the viewer's entry point)

// One mesh primitive that has morph targets.
struct MorphPrimitive {
    int mesh = -1, primitive = -1; // indices into the document's meshes / primitives
    std::string where;             // "meshes[2].primitives[0]", for messages
    std::string mesh_name;
    size_t vertex_count = 0;
    size_t target_count = 0;
    std::vector<float> base;       // vertex_count * 3: POSITION (dequantized / Draco-decoded)
    std::vector<float> targets;    // target_count * vertex_count * 3 POSITION deltas; targets that
                                   // have no POSITION accessor read as zeros
    std::vector<uint32_t> indices; // triangle list; 0, 1, 2 ... when the primitive has none
    std::vector<std::string> target_names; // mesh.extras.targetNames when present
    std::vector<float> weights;            // mesh.weights (default weights), or zeros
    bool compressed = false;               // the targets came from EXT_hdmc_morph_compression
    bool draco_base = false;               // the base came from KHR_draco_mesh_compression
    bool stream_base = false;    // POSITION and indices came from the stream (the input's order)
    // A delta stream ("delta": true): its frames are base-relative, frame k shows as
    // base + (frame k - frame 0).
    bool delta = false;
    std::vector<uint8_t> stream; // the HDMC stream, when compressed (for hdmc_decoder_create)
    // NORMAL of the base, vertex_count * 3, as the file gives it (dequantized, Draco-decoded);
    // empty when the primitive has no NORMAL attribute.
    std::vector<float> normals;
    // target_count * vertex_count * 3 NORMAL deltas (shown normal of target t = normals +
    // normal_targets[t], before normalisation), decoded from the extension's NORMAL stream when
    // it has one, else read from the accessors; targets without NORMAL read as zeros. Empty when
    // no target has NORMAL, and for a NORMAL stream when decode_targets is false.
    std::vector<float> normal_targets;
    // The extension's NORMAL stream (frame 0 = normals, frame t + 1 = target t's), when it has
    // one: what a player decodes.
    std::vector<uint8_t> normal_stream;
};

// A `weights` animation channel: keys for one node's mesh.
struct WeightsTrack {
    int animation = -1, channel = -1, node = -1, mesh = -1;
    std::string animation_name;
    std::string interpolation; // "LINEAR", "STEP" or "CUBICSPLINE"
    std::vector<float> times;  // key times in seconds
    std::vector<float> values; // times.size() * targets (x3 for CUBICSPLINE: in, value, out)
};

struct MorphDocument {
    std::vector<MorphPrimitive> primitives;
    std::vector<WeightsTrack> tracks;
};

// Loads a .glb or .gltf (external or data-URI buffers) and returns every primitive with
// morph targets, with EXT_hdmc_morph_compression targets decoded when decode_targets is true
// (otherwise `targets` and `normal_targets` stay empty for compressed streams and `stream` /
// `normal_stream` hold the bytes; the streams are decoded once all the same, so that a damaged
// one is refused here). Throws Error, also when the file claims more than limits allow or the
// data returned (positions, normals, indices, streams) would exceed limits.max_memory.
MorphDocument load_morph_document(const std::string& path, bool decode_targets = true,
                                  const Limits& limits = Limits());

// The angle between two directions in degrees, 0 ... 180, whatever their lengths (what a
// renderer shows after normalising them); -1 when either has zero length. The angular error of
// NORMAL and TANGENT targets wherever hdmc reports one (encode, eval, the viewer).
double degrees_between(const float* a, const float* b);

// What a match_vertices search cost: steps (tree nodes, candidates and the targets summed in
// their trajectory scores) and the budget it may not exceed, (points + vertices) x (16 log2
// vertices + 4 targets) and a little more.
struct MatchStats {
    size_t steps = 0, budget = 0;
};

// For each vertex of `decoded`, the vertex of `original` it shows: the identity, unless decoded
// has a Draco base and original has not (KHR_draco_mesh_compression renumbers the vertices, and
// may split some, so the counts may differ); then the original vertex whose trajectory (base +
// every target, and the normals, which tell apart the coincident vertices of a hard edge) lies
// nearest, the lowest index of equally near ones. *identity (may be null) says which; *stats
// (may be null) what the search cost. Throws Error when the target counts differ, or the vertex
// counts without a Draco base; with one, when a point lies farther than 1/16 of the original's
// diagonal from every original vertex, or the points lie so evenly about one another that the
// search would exceed its budget (n log n steps), or a value is not finite.
std::vector<uint32_t> match_vertices(const MorphPrimitive& original, const MorphPrimitive& decoded,
                                     bool* identity = nullptr, MatchStats* stats = nullptr);

// Decodes one EXT_hdmc_morph_compression stream into target deltas.
// deltas: receives target_count * vertex_count * 3 floats (decoded frame t+1 minus base)
// base: the primitive's POSITION, vertex_count * 3 floats; nullptr for a delta stream
//       ("delta": true), whose targets are relative to its own decoded frame 0
// Throws Error (prefixed with where) when the stream is bad or does not match the counts.
void decode_morph_stream(std::vector<float>& deltas, const uint8_t* stream, size_t size,
                         const float* base, size_t vertex_count, size_t target_count,
                         const std::string& where);

// ------------------------------------------------------------------------------------------------
// Converting

// What becomes of NORMAL and TANGENT morph targets (mesh caches exported with smooth shading
// carry them; Blender writes them by default).
enum class TargetAttributes {
    compress, // one HDMC stream each, within normal_step (default)
    keep,     // plain accessors, as in the input
    drop,     // removed: players then shade every frame with the base's normals
};

// Precisions of what EXT_meshopt_compression codes (EncodeOptions::scene_precision): the rest
// of the scene and the attributes besides POSITION of stream-base primitives. Each errs no more
// than gltfpack's default for the same data (-vp 14, -vn 8, -vt 12, -vc 8, -ar 12, -at 16,
// -as 16), but for rotations with a component of exactly +-1 (below). Only filters whose decoding
// is exact are used (none, exponential): meshoptimizer's octahedral and quaternion decoders round
// differently from one build and version to another, so what a player shows would not be what `hdmc
// decode` writes (docs/RESULTS.md measures what they would save).
struct ScenePrecision {
    // Grid bits: positions on one grid over the largest extent of every coded mesh (floats
    // through the exponential filter, so the node hierarchy and skins stay as they are);
    // texcoords and colors over each accessor's extent (16-bit normalized integers on that grid
    // when in [0, 1], else the exponential filter).
    int position_bits = 14, texcoord_bits = 12, color_bits = 8;
    int normal_bits = 8;        // NORMAL and TANGENT: 8-bit normalized (KHR_mesh_quantization)
    // Exponential-filter mantissa of animated rotations: a component errs by half a step,
    // 2^-13 while the largest is below 1 in magnitude, 2^-12 when one is exactly +-1 (then the
    // others are near 0); gltfpack's 12-bit quaternions err by half of 2^-11.5, 2^-12.5.
    int rotation_bits = 13;
    int vector_bits = 16;       // the same for translations and scales
    int morph_weight_bits = 16; // and animated morph weights
    // Skin weights are 8-bit normalized (summing to 255 exactly); joints, indices, inverse bind
    // matrices and key times are coded losslessly.
    bool reorder = true; // vertex cache, then fetch order, for primitives that own their data
};

struct EncodeOptions {
    hdmc_encode_options codec;  // structure, predictor ... ; codec.step is ignored (see step)
    double step = 0;            // > 0: quantizer step; 0: per mesh, bounding-box diagonal / 1000
    bool auto_structure = true; // try ipp, ibp, ltr and hmocc, keep the smallest stream
    // Compress the base (POSITION, indices and the other attributes); false keeps plain base
    // data for runtimes without Draco or meshopt (--raw-base).
    bool draco_base = true;
    // With draco_base: a primitive takes its base positions and triangles from its HDMC stream
    // (frame 0 and the connectivity it codes anyway; a non-indexed primitive gets an indices
    // accessor); false: a KHR_draco_mesh_compression base for every primitive (--draco-base).
    bool base_in_stream = true;
    // With base_in_stream: the other attributes of such a primitive (normals, UVs, colors,
    // joints, weights) go with EXT_meshopt_compression at scene_precision; false (--no-meshopt):
    // only primitives of POSITION alone take their base from the stream, the others get a
    // Draco base, and the rest of the scene stays plain.
    bool meshopt_attributes = true;
    // With meshopt_attributes: a primitive's base positions err no more than the scene's
    // position grid (ScenePrecision::position_bits), as gltfpack's default: when its stream's
    // quantizer is coarser, the base stays the file's, coded with EXT_meshopt_compression like
    // any other mesh, and the stream (which still codes frame 0, as its I-frame) supplies the
    // targets against it. false (--coarse-base; mesh caches from `convert`, whose frame 0 is one
    // frame among the others): the stream supplies the base at its own step.
    bool fine_base = true;
    // With meshopt_attributes, the rest of the scene is coded too (false: --morph-only).
    bool scene = true;
    ScenePrecision scene_precision;
    bool fallback = false; // keep plain (decoded) target data for loaders without the extension
    TargetAttributes normals = TargetAttributes::compress; // NORMAL and TANGENT targets
    // Quantizer step of their streams, in the units of a unit normal: each coordinate errs by at
    // most (0.5 + deadzone) * step: at the default 1/128, 0.26 degrees mean and 0.85 at most on
    // Blender exports (gltfpack: 1.1-11 mean, 72-90 at most; docs/RESULTS.md, "NORMAL targets").
    double normal_step = 1.0 / 128;
    int draco_position_bits = 14, draco_normal_bits = 10, draco_texcoord_bits = 12,
        draco_generic_bits = 12;
    bool quiet = true; // no progress on stderr
    Limits limits;
    EncodeOptions();
};

struct PrimitiveReport {
    std::string where;
    size_t vertices = 0, targets = 0;
    std::string structure; // "ipp", ...
    double step = 0;
    size_t stream_bytes = 0;       // the HDMC bufferView
    size_t raw_bytes = 0;          // float32 POSITION target data it replaces
    double rms = 0, max_error = 0; // of decoded targets against the input (target frames only)
    bool draco_base = false;
    // Why a primitive meant for a Draco base kept a plain one (empty when it did not).
    std::string draco_skipped;
    bool stream_base = false; // POSITION and indices supplied by the stream
    struct Attribute {        // a NORMAL or TANGENT stream, or targets dropped
        std::string name;     // "NORMAL", "TANGENT"
        size_t stream_bytes = 0, raw_bytes = 0;
        double step = 0; // of its stream, in unit-normal units (0: no stream)
        double mean_degrees = 0, max_degrees = 0; // angle of shown vs input, over target vertices
        bool dropped = false;
    };
    std::vector<Attribute> attributes;
};

struct FileReport {
    size_t in_bytes = 0, out_bytes = 0;
    std::vector<PrimitiveReport> primitives;
    double rms = 0, max_error = 0; // over every compressed target vertex
    double seconds = 0;
};

struct Output {
    std::vector<uint8_t> bytes; // the file to write
    FileReport report;
};

// Compresses every primitive with POSITION morph targets and (EncodeOptions::scene) the rest
// of the scene; images and what it cannot code pass through.
// glb selects the container of the output (.glb, else .gltf with a data-URI buffer).
Output encode_file(const std::string& in_path, bool glb, const EncodeOptions& options);

// Replaces every EXT_hdmc_morph_compression primitive by plain target accessors.
Output decode_file(const std::string& in_path, bool glb, const Limits& limits = Limits());

// Describes the morph primitives of a file (compressed or not) without decoding the streams.
FileReport describe_file(const std::string& path, const Limits& limits = Limits());

// Builds a mesh-cache glTF from a dynamic mesh: base = frame 0, one morph target per later
// frame, one `weights` animation with one LINEAR key per frame at fps and one-hot weights
// (sparse output accessor). Compressed when options is non-null. frame_count must be >= 2.
// with_normals: also a NORMAL attribute and NORMAL targets, each frame's area-weighted vertex
// normals (what a smooth-shaded export carries).
Output build_mesh_cache(const float* positions, size_t vertex_count, size_t frame_count,
                        const uint32_t* indices, size_t triangle_count, double fps,
                        const std::vector<std::string>& target_names, bool glb,
                        const EncodeOptions* options, bool with_normals = false);

// ------------------------------------------------------------------------------------------------
// I-frame comparison (draco_compare.cpp)

struct IFrameResult {
    std::string codec; // "hdmc", "draco-edgebreaker", "draco-sequential"
    int bits = 0;      // Draco position quantisation bits (0 for hdmc)
    double step = 0;   // HDMC step (0 for Draco)
    size_t bytes = 0;  // whole encoded mesh, connectivity included
    double rms = 0;    // Euclidean vertex RMS against the input
};

// Codes one mesh (positions + triangles) with HDMC intra coding at each step and with Draco at
// each quantisation in [min_bits, max_bits], Edgebreaker and sequential. Throws Error, also
// when Draco cannot code the mesh or would need more than max_memory bytes (0: no limit).
std::vector<IFrameResult> compare_iframe(const float* positions, size_t vertex_count,
                                         const uint32_t* indices, size_t triangle_count,
                                         const std::vector<double>& steps, int min_bits,
                                         int max_bits, size_t max_memory = 0);

// Reads the first frame-like mesh of a glTF file for compare_iframe: the base of the first
// primitive with morph targets (or the first triangle primitive).
void load_base_mesh(const std::string& path, std::vector<float>& positions,
                    std::vector<uint32_t>& indices);

} // namespace hdmc::gltf
