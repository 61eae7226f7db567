// libFuzzer target: `hdmc encode` of a glTF file (encode_file) on arbitrary bytes as a .glb or
// .gltf; whatever it produces must load and decode again.
// gltf::Error is the expected outcome of bad input; any other exception, a crash, a sanitizer
// report, a hang or a blow-up past -rss_limit_mb is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz_file.h"
#include "gltf_codec.h"

namespace {

namespace gltf = hdmc::gltf;

gltf::EncodeOptions options(bool draco_base) {
    gltf::EncodeOptions o;
    o.auto_structure = false; // one encode per primitive: the fuzzer wants breadth, not four tries
    o.quiet = true;
    o.draco_base = draco_base;
    o.limits.max_memory = size_t(64) << 20; // huge claims are refused quickly, not allocated
    return o;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const fuzz::ScratchDir scratch("gltf-encode");
    static const gltf::EncodeOptions plain = options(false), draco = options(true);
    bool glb_in = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
    scratch.clear();
    std::string path = scratch.write(glb_in ? "in.glb" : "in.gltf", data, size);

    // The low bits of the size pick the output container and the Draco base, so every input
    // reaches each combination after a one-byte mutation.
    bool glb_out = size & 1;
    const gltf::EncodeOptions& o = (size & 2) ? draco : plain;
    gltf::Output out;
    try {
        out = gltf::encode_file(path, glb_out, o);
    } catch (const gltf::Error&) {
        return 0;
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
