// libFuzzer target: `hdmc encode` of a glTF file (encode_file) on arbitrary bytes as a .glb or
// .gltf, with each base choice (--raw-base, the default stream base, --draco-base, --no-meshopt);
// whatever it produces must load and decode again. One choice runs `hdmc compare-iframe` on the
// file instead (load_base_mesh, then HDMC and Draco on its base mesh).
// gltf::Error is the expected outcome of bad input; any other exception, a crash, a sanitizer
// report, a hang or a blow-up past -rss_limit_mb is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli.h"
#include "fuzz_file.h"
#include "gltf_codec.h"

namespace {

namespace gltf = hdmc::gltf;

// The base choices of `hdmc encode`. Draco's encoder sees a primitive with --draco-base, or with
// --no-meshopt when it has attributes besides POSITION; the default takes the base from the
// stream, so without these choices fuzzing never reached it.
enum Base { kRawBase, kStreamBase, kDracoBase, kNoMeshopt, kCompareIFrame, kChoices };

gltf::EncodeOptions options(Base base) {
    gltf::EncodeOptions o;
    o.auto_structure = false; // one encode per primitive: the fuzzer wants breadth, not four tries
    o.quiet = true;
    o.draco_base = base != kRawBase;
    o.base_in_stream = base != kDracoBase;
    o.meshopt_attributes = base != kNoMeshopt;
    o.limits.max_memory = size_t(64) << 20; // huge claims are refused quickly, not allocated
    return o;
}

// `hdmc compare-iframe IN` at one Draco quantisation (the CLI's 8..16 would cost 9 times as much)
// picked by the size, and one HDMC step, the CLI's middle one.
void compare_iframe(const std::string& path, size_t size) {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    try {
        gltf::load_base_mesh(path, pos, idx);
    } catch (const gltf::Error&) {
        return;
    }
    size_t V = pos.size() / 3;
    if (V > (1u << 16) || idx.size() / 3 > (1u << 15)) return; // keeps each run in milliseconds
    hdmc::cli::Sequence first; // the CLI's steps derive from its bounding box
    first.vertex_count = V;
    first.frame_count = 1;
    first.positions = pos;
    double diag = hdmc::cli::bounding_box_diagonal(first);
    int bits = 1 + int((size >> 5) % 30);
    try {
        gltf::compare_iframe(pos.data(), V, idx.data(), idx.size() / 3,
                             {diag > 0 ? diag / 1000 : 1e-3}, bits, bits, size_t(64) << 20);
    } catch (const gltf::Error&) {
    }
}

fuzz::ScratchDir& planted(fuzz::ScratchDir& s) {
    s.plant_neighbours();
    return s;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // Its inputs' URIs can name the neighbours (fuzz_file.h); no output may hold what lies
    // outside the folder.
    static fuzz::ScratchDir dir("gltf-encode");
    static const fuzz::ScratchDir& scratch = planted(dir);
    static const gltf::EncodeOptions choices[kChoices - 1] = {
        options(kRawBase), options(kStreamBase), options(kDracoBase), options(kNoMeshopt)};
    bool glb_in = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
    scratch.clear();
    std::string path = scratch.write(glb_in ? "in.glb" : "in.gltf", data, size);

    // The size picks the output container and the base choice, so every input reaches each
    // combination after a mutation or two that add or remove bytes.
    bool glb_out = size & 1;
    Base base = Base((size >> 1) % kChoices);
    if (base == kCompareIFrame) {
        compare_iframe(path, size);
        return 0;
    }
    const gltf::EncodeOptions& o = choices[base];
    gltf::Output out;
    try {
        out = gltf::encode_file(path, glb_out, o);
    } catch (const gltf::Error&) {
        return 0;
    }
    if (fuzz::ScratchDir::leaks(out.bytes)) {
        std::fprintf(stderr, "encode_file output holds a file from outside the input's folder\n");
        std::abort();
    }
    std::string again =
        scratch.write(glb_out ? "out.glb" : "out.gltf", out.bytes.data(), out.bytes.size());
    try {
        gltf::load_morph_document(again, true, o.limits);
    } catch (const gltf::Error& e) {
        std::fprintf(stderr, "encode_file output refused on reload: %s\n", e.what());
        std::abort();
    }
    return 0;
}
