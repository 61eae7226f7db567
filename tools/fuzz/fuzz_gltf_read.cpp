// libFuzzer target: the glTF reading paths on arbitrary bytes as a .glb or .gltf file: the
// viewer's load_morph_document (streams decoded), `hdmc info` (describe_file) and `hdmc decode`
// (decode_file), whose output must then load again.
// gltf::Error is the expected outcome of bad input; any other exception, a crash, a sanitizer
// report, a hang or a blow-up past -rss_limit_mb is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_file.h"
#include "gltf_codec.h"

namespace {

namespace gltf = hdmc::gltf;

gltf::Limits small_limits() {
    gltf::Limits l;
    l.max_memory = size_t(64) << 20; // huge claims are refused quickly, not allocated
    return l;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const fuzz::ScratchDir scratch("gltf-read");
    static const gltf::Limits limits = small_limits();
    // The loader tells .glb from .gltf by the magic, not the name; the name only reads well.
    bool glb_in = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
    scratch.clear();
    std::string path = scratch.write(glb_in ? "in.glb" : "in.gltf", data, size);

    try {
        gltf::load_morph_document(path, true, limits);
    } catch (const gltf::Error&) {
    }
    try {
        gltf::describe_file(path, limits);
    } catch (const gltf::Error&) {
    }
    gltf::Output out;
    bool glb_out = size & 1;
    try {
        out = gltf::decode_file(path, glb_out, limits);
    } catch (const gltf::Error&) {
        return 0;
    }
    // What `hdmc decode` writes must be a file hdmc itself accepts: a refusal here means the
    // input was passed through half-checked.
    std::string again =
        scratch.write(glb_out ? "out.glb" : "out.gltf", out.bytes.data(), out.bytes.size());
    try {
        gltf::load_morph_document(again, true, limits);
    } catch (const gltf::Error& e) {
        std::fprintf(stderr, "decode_file output refused on reload: %s\n", e.what());
        std::abort();
    }
    return 0;
}
