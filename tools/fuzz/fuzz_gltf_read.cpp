// libFuzzer target: the glTF reading paths on arbitrary bytes as a .glb or .gltf file: the
// viewer's load_morph_document (streams decoded), `hdmc info` (describe_file) and `hdmc decode`
// (decode_file), whose output must then load again. Each input takes one of the three, by its
// size modulo 3 (mutations change sizes all the time, so every path sees every kind of input):
// running all three parsed the JSON up to eight times per input. HDMC_FUZZ_EVERY_PATH=1 runs
// all three on every input (tools/test.sh does, for the reproducers).
// Beside the input lie files its URIs can name (fuzz_file.h's neighbours: a FIFO, a symlink out
// of the folder, a subfolder); no output may hold what lies outside the folder.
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

fuzz::ScratchDir& planted(fuzz::ScratchDir& s) {
    s.plant_neighbours();
    return s;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static fuzz::ScratchDir dir("gltf-read");
    static const fuzz::ScratchDir& scratch = planted(dir);
    static const gltf::Limits limits = small_limits();
    // The loader tells .glb from .gltf by the magic, not the name; the name only reads well.
    bool glb_in = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
    scratch.clear();
    std::string path = scratch.write(glb_in ? "in.glb" : "in.gltf", data, size);

    static const bool every_path = std::getenv("HDMC_FUZZ_EVERY_PATH") != nullptr;
    if (every_path || size % 3 == 0) {
        try {
            gltf::load_morph_document(path, true, limits);
        } catch (const gltf::Error&) {
        }
        if (!every_path) return 0;
    }
    if (every_path || size % 3 == 1) {
        try {
            gltf::describe_file(path, limits);
        } catch (const gltf::Error&) {
        }
        if (!every_path) return 0;
    }
    gltf::Output out;
    bool glb_out = (size / 3) & 1;
    try {
        out = gltf::decode_file(path, glb_out, limits);
    } catch (const gltf::Error&) {
        return 0;
    }
    if (fuzz::ScratchDir::leaks(out.bytes)) {
        std::fprintf(stderr, "decode_file output holds a file from outside the input's folder\n");
        std::abort();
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
