// Internals of the glTF layer, shared by its files: the loaded document (gltf_doc.cpp), its
// morph primitives (gltf_prim.cpp), output assembly (gltf_assemble.cpp) and the codec
// (gltf_codec.cpp, gltf_morph.cpp, gltf_mesh_cache.cpp). Not installed; callers use
// gltf_codec.h. Everything read from a file has been checked by load_doc before these see it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "gltf_codec.h"

namespace hdmc::gltf::detail {

constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";
constexpr int kModeTriangles = 4;

std::string prim_name(size_t m, size_t p);

// ------------------------------------------------------------------------------------------------
// Loading

// A bufferView the output codes with EXT_meshopt_compression: input is what the mode's encoder
// takes (filtered when filter is not NONE); the view's pending bytes are what a decoder gets
// back. A view an input had compressed keeps its coded bytes instead (coded; input empty) and
// its filter: it is written byte for byte as it came, since nothing changes a view in place.
struct MeshoptView {
    std::vector<uint8_t> input;
    size_t count = 0, stride = 0;
    std::string filter;              // "NONE", "EXPONENTIAL", or an input's "OCTAHEDRAL", ...
    std::string mode = "ATTRIBUTES"; // or "TRIANGLES", "INDICES"
    std::vector<uint8_t> coded;      // an input's compressed bytes, written as they are
};

// A loaded document. `pending` holds the bytes of bufferViews created by this run (their
// `buffer` is -1 until the output is assembled), and also those an input's
// EXT_meshopt_compression views decode to.
struct Doc {
    std::string file;
    Limits limits;
    tinygltf::Model model;
    size_t in_bytes = 0;
    size_t json_bytes = 0; // of the JSON text, which lives on parsed in model and original
    std::map<int, std::vector<uint8_t>> pending;
    std::map<int, MeshoptView> meshopt; // pending views the output codes with meshopt
    nlohmann::json original;            // the input's JSON, for restoring what tinygltf drops

    [[noreturn]] void fail(const std::string& what) const { throw Error(file + ": " + what); }
};

// Morph-target attributes besides POSITION that may be coded as streams of their own (VEC3
// deltas in targets; TANGENT's base is VEC4, of which xyz is coded).
constexpr const char* kStreamAttributes[] = {"NORMAL", "TANGENT"};

struct HdmcExt {
    int buffer_view = -1;                  // the POSITION stream
    std::map<std::string, int> attributes; // further streams: NORMAL, TANGENT -> bufferView
    bool base = false; // the stream supplies POSITION (its frame 0) and the indices
    // Targets are the stream's frames minus its frame 0 (which codes no base: zeros), not
    // minus the file's POSITION. Exclusive with base.
    bool delta = false;
};

struct DracoExt {
    int buffer_view = -1;
    std::map<std::string, int> attributes;
};

struct Prim {
    size_t mesh = 0, prim = 0;
    std::string where;
    size_t V = 0, T = 0;
    std::vector<float> base; // V * 3
    std::vector<uint32_t> indices;
    std::vector<int> target_position; // accessor per target, -1 when the target has no POSITION
    // NORMAL and TANGENT (xyz) of the base as the file gives them (Draco-decoded when so coded),
    // V * 3 each; present when the primitive has the attribute.
    std::map<std::string, std::vector<float>> base_attributes;
    bool draco = false, hdmc = false;
    DracoExt draco_ext;
    HdmcExt hdmc_ext;
};

// Reads, checks (gltf_validate) and parses a .glb or .gltf. Throws Error.
Doc load_doc(const std::string& path, const Limits& limits);

// The external files of a document (gltf_resources.cpp), read before tinygltf parses it: path as
// tinygltf asks for it -> bytes, and how many buffers and images name it.
struct Resources {
    struct File {
        std::vector<uint8_t> bytes;
        int uses = 0;
    };
    std::map<std::string, File> files;
};
// Reads every file the buffers and images of j name (URIs relative to base_dir, the folder
// tinygltf is given), under the rules of gltf_resources.cpp; spent grows by the bytes read and
// is checked against d.limits.max_memory. Throws Error.
void read_resources(const Doc& d, const nlohmann::json& j, const std::string& base_dir,
                    Resources& out, size_t& spent);
// tinygltf file-system callbacks that serve r's files and nothing else, and write nothing.
tinygltf::FsCallbacks resource_callbacks(Resources& r);

uint32_t le32(const uint8_t* p);
// A GLB of json_text and, when bin is not null, a BIN chunk of bin_size bytes.
std::vector<uint8_t> make_glb(std::string json_text, const uint8_t* bin, size_t bin_size);
// tinygltf image writer that keeps each image's uri (images are never re-encoded).
bool keep_image_uri(const std::string*, const std::string*, const tinygltf::Image* image, bool,
                    std::string* out_uri, void*);

// ------------------------------------------------------------------------------------------------
// Accessors

size_t component_size(int component_type); // 0 for an unknown type
// One component as a number: normalized integers scaled to [0, 1] or [-1, 1] when normalized.
double read_component(const uint8_t* p, int component_type, bool normalized);
int type_components(int type);             // 0 for an unknown type
// The bytes of a bufferView (pending or in a buffer), checked against its buffer.
const uint8_t* view_bytes(const Doc& d, int view, const std::string& where, size_t* length);
const tinygltf::Accessor& accessor_at(const Doc& d, int index, const std::string& where);
// An accessor as doubles (zeros without a bufferView, sparse substitution applied); want_type
// -1 accepts any type.
std::vector<double> read_accessor(const Doc& d, int index, const std::string& where, int want_type);
std::vector<float> to_float(const std::vector<double>& v);
// The first three of n components of each of V elements (NORMAL and TANGENT bases).
template <typename T> std::vector<float> xyz_of(const T* v, size_t V, size_t n) {
    std::vector<float> out(V * 3);
    for (size_t i = 0; i < V; ++i)
        for (size_t c = 0; c < 3; ++c)
            out[i * 3 + c] = float(v[i * n + c]);
    return out;
}
// Floats in an accessor's componentType (KHR_mesh_quantization rules); stored receives the
// values as stored, for min/max.
std::vector<uint8_t> pack_components(const std::vector<float>& v, int component_type,
                                     bool normalized, std::vector<double>& stored);
void set_min_max(tinygltf::Accessor& a, const std::vector<double>& stored, int components);
double round_outward(double v, bool up);
// The one memory account of a conversion: the bytes the document holds (buffers, images,
// pending views and their meshopt inputs), which every large allocation adds to, checked before
// it is made. check_budget refuses (Error naming what) when they and `more` bytes would exceed
// d.limits.max_memory.
size_t doc_bytes(const Doc& d);
size_t data_bytes(const Doc& d); // doc_bytes without the parsed JSON: what an output copies
void check_budget(const Doc& d, double more, const std::string& what);
// One HDMC stream of frames (V x F, frame-major) with options c; recon receives what a decoder
// gets back. The destination is not zero-filled: the bound allows ten bytes a coordinate, of
// which a stream writes a small part, and pages never written are never backed by memory.
std::vector<uint8_t> encode_stream(const Doc& d, const std::vector<float>& frames, size_t V,
                                   size_t F, const std::vector<uint32_t>& indices, size_t triangles,
                                   const hdmc_encode_options& c, std::vector<float>& recon,
                                   const std::string& where);
// Bytes the encoding of a primitive holds besides the document (frames, reconstructions,
// libhdmc's working memory): what compress_doc checks before reading its frames.
double encode_bytes(size_t V, size_t F, size_t triangles, const hdmc_encode_options& c,
                    size_t candidates, bool reordered);
// A bufferView created by this run; its bytes join a buffer in assemble().
int add_pending_view(Doc& d, std::vector<uint8_t> bytes, int target, const std::string& name = "");

// ------------------------------------------------------------------------------------------------
// Extensions and morph primitives

HdmcExt parse_hdmc_ext(const tinygltf::Value& v);
DracoExt parse_draco_ext(const Doc& d, const tinygltf::Value& v, const std::string& where);
bool has_position_target(const tinygltf::Primitive& p);
// The base and layout of one primitive with targets (not the target data).
Prim read_prim(const Doc& d, size_t mesh, size_t primitive);
// Absolute frames: frame 0 = base, frame t + 1 = base + target t.
std::vector<float> read_frames(const Doc& d, const Prim& r);
std::vector<Prim> morph_prims(const Doc& d);
// Reads a stream's header, checks its counts against r's and decodes its connectivity block
// (into triangles when not null); where names it in messages (default: the primitive's
// extension).
void check_stream(const Doc& d, const Prim& r, const uint8_t* bytes, size_t length,
                  hdmc_stream_info& info, const std::string& where = "",
                  std::vector<uint32_t>* triangles = nullptr);
// The primitive's HDMC stream, checked against its counts and decoded into target deltas (also
// for info: a stream is known good only once it decodes).
std::pair<const uint8_t*, size_t> prim_stream(const Doc& d, const Prim& r, hdmc_stream_info& info,
                                              std::vector<float>& deltas);
void decode_prim_stream(const Doc& d, const Prim& r, std::vector<float>& deltas);

// ------------------------------------------------------------------------------------------------
// EXT_meshopt_compression (gltf_meshopt.cpp)

// Before tinygltf parses the JSON: a fallback buffer has no bytes and no uri, which tinygltf
// would take for the GLB's binary chunk (or refuse in a .gltf); it gets a stand-in of 3 bytes.
void hide_meshopt_fallbacks(nlohmann::json& j);
// After it: decodes every compressed bufferView of j (the input's JSON) that something uses into
// d.pending, checking every field, the source range and the memory budget first, and keeps its
// coded bytes in d.meshopt, written as they are if it reaches the output. Throws Error.
void decode_meshopt_views(Doc& d, const nlohmann::json& j);
// Any pending view the output codes with meshopt: input is what the mode's encoder takes (the
// filtered values; empty: the pending bytes themselves), decoded what a decoder gets back.
// vertex: the view holds vertex attributes, so it has a byteStride. Returns the view.
int add_meshopt_view(Doc& d, std::vector<uint8_t> input, std::vector<uint8_t> decoded, size_t count,
                     size_t stride, const char* filter, const char* mode, int target, bool vertex);
// assemble() writes a meshopt view's coded bytes in the output buffer, then describes it here.
struct MeshoptWritten {
    int view = -1; // in the output
    size_t coded_length = 0, count = 0, stride = 0;
    std::string filter, mode;
};
// Appends the coded view (pending: its pending bytes) to data; returns its length.
size_t append_meshopt_view(const MeshoptView& view, const uint8_t* pending,
                           std::vector<uint8_t>& data);
// Turns the written views of the serialised JSON j into EXT_meshopt_compression views over a
// fallback buffer and declares the extension (required: the file has no uncompressed copy).
void describe_meshopt_views(nlohmann::json& j, const std::vector<MeshoptWritten>& written);

// ------------------------------------------------------------------------------------------------
// Output

// Every bufferView the document uses, by the references this layer knows (gltf_assemble.cpp):
// the others never reach an output.
void mark_views(const Doc& d, std::vector<bool>& used);
// The JSON text of a GLB (gltf_json.cpp): without members that equal their default, numbers
// with the fewest digits that read back as the same float32 (extras keep theirs).
std::string compact_json(nlohmann::json& j);
// Rebuilds the document into one buffer holding exactly the used bufferViews; returns the file.
std::vector<uint8_t> assemble(Doc& d, bool glb);

// Compresses the targets of every eligible primitive of d in place (gltf_codec.cpp); the mesh
// cache builder runs it on the document it made.
FileReport compress_doc(Doc& d, const EncodeOptions& o);

// Vertex cache, then fetch order, what the meshopt codecs code best (gltf_scene.cpp): indices
// (of V vertices) reordered and renumbered in place; returns old vertex -> new (~0u: unused,
// dropped), unique the vertices kept.
std::vector<unsigned> cache_fetch_order(std::vector<unsigned>& indices, size_t V, size_t& unique);
// The step of the position grid of the scene: `bits` over the largest extent of every
// primitive's POSITION bounds (gltf_scene.cpp; 0 without any).
double scene_position_grid(const Doc& d, int bits);
// Codes r.base as the scene's rules code positions, now (a POSITION accessor on its own meshopt
// view, which compress_scene then leaves as it is), and gives r.base the values a decoder gets:
// what a delta stream's targets are then shown on. Left plain when the filter cannot hold it.
void code_base_positions(Doc& d, const ScenePrecision& p, Prim& r, std::vector<int>& uses);
// Codes with EXT_meshopt_compression (gltf_scene.cpp), at the precisions of
// o.scene_precision, the attributes besides POSITION of primitives whose stream supplies the
// base, and with `everything` each accessor that only other primitives without targets,
// skins and animations refer to. uses: accessor_uses of the model.
void compress_scene(Doc& d, const EncodeOptions& o, const std::vector<int>& uses, bool everything);

void add_unique(std::vector<std::string>& list, const std::string& s);
void remove_all(std::vector<std::string>& list, const std::string& s);
// How many places refer to each accessor (so a shared target accessor is copied, not cleared).
std::vector<int> accessor_uses(const tinygltf::Model& m);
// True when every extension the file uses is one whose accessor references this layer knows
// (or that has none), so accessors can be renumbered safely.
bool accessor_refs_known(const tinygltf::Model& m);
// Points every `attribute` target of compressed primitive r at one accessor whose min/max bound
// them all: the extension supplies target t's values by its position in `targets`, so the
// per-target accessors only repeat JSON. Only when each is r's own placeholder (no data, name or
// extras) of one layout; returns the accessors this left unused (none when it did nothing).
std::vector<int> share_target_accessors(Doc& d, Prim& r, const std::string& attribute,
                                        std::vector<int>& uses);
// Removes those of `dead` that nothing refers to and renumbers every accessor reference (and
// the input JSON that restore_extras matches by index).
void remove_accessors(Doc& d, std::vector<int> dead);
// Puts a in place of accessor `index` when nothing else refers to it (so its old data goes away),
// else (or for index -1) appends it; returns the index the referrer now uses.
int replace_accessor(Doc& d, std::vector<int>& uses, int index, tinygltf::Accessor a);
// Writes deltas (V * 3 floats) into POSITION target t of the primitive: as plain data, or
// (plain == false) as an accessor without bufferView whose min/max bound the decoded data.
// The same for another target attribute (NORMAL, TANGENT) that target t has.
void store_target(Doc& d, Prim& r, size_t t, const float* delta, bool plain,
                  std::vector<int>& uses);
void store_target_attribute(Doc& d, Prim& r, size_t t, const std::string& attribute,
                            const float* delta, bool plain, std::vector<int>& uses);
// Decodes one HDMC stream of r's frame layout (check_stream, then every frame) into deltas
// against base (V * 3; nullptr: against the stream's own frame 0), naming `where`. Returns the
// stream's header.
hdmc_stream_info decode_stream_deltas(const Doc& d, const Prim& r, const uint8_t* bytes,
                                      size_t length, const float* base, const std::string& where,
                                      std::vector<float>& deltas);

// ------------------------------------------------------------------------------------------------
// NORMAL and TANGENT targets (gltf_attributes.cpp)

// Codes, keeps or drops (o.normals) the NORMAL and TANGENT targets of r after its POSITION
// stream was made with `structure`; adds their streams to the extension object ext and their
// figures to report. input_base: those base attributes as the input had them (input order);
// order: decoded point -> input vertex when a Draco base reordered them (empty: identity).
void code_target_attributes(Doc& d, Prim& r, const EncodeOptions& o, hdmc_structure structure,
                            const std::map<std::string, std::vector<float>>& input_base,
                            const std::vector<uint32_t>& order, std::vector<int>& uses,
                            PrimitiveReport& report, tinygltf::Value::Object& ext);
// Decodes every attribute stream of a compressed primitive (refusing a bad one). With uses, the
// decoded deltas become plain target accessors; reports, when given, receives their figures.
void decode_target_attributes(Doc& d, Prim& r, std::vector<int>* uses,
                              std::vector<PrimitiveReport::Attribute>* reports);

} // namespace hdmc::gltf::detail
