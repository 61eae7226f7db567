// hdmc-view: loading inputs into a Sequence (see input.h).

#include "input.h"

#include <algorithm>
#include <cmath>
#include <sys/stat.h>

#include "cli.h" // read_obj_sequence, raw_bytes: the same reader and size convention as `hdmc`

namespace hdmc::view {

namespace {

// The CLI's `hdmc sample` defaults, so `hdmc-view --sample` shows the same tube.
constexpr uint32_t kSampleFrames = 120, kSampleRings = 48, kSampleSegments = 64;

std::shared_ptr<Sequence> make_sample() {
    auto s = std::make_shared<Sequence>();
    s->name = "built-in sample (twisting tube)";
    s->vertex_count = hdmc_sample_vertex_count(kSampleRings, kSampleSegments);
    s->frame_count = kSampleFrames;
    s->positions.resize(s->vertex_count * 3 * s->frame_count);
    s->indices.resize(hdmc_sample_triangle_count(kSampleRings, kSampleSegments) * 3);
    hdmc_generate_sample(s->positions.data(), s->indices.data(), kSampleRings, kSampleSegments,
                         kSampleFrames);
    return s;
}

std::string base_name(std::string path) {
    while (path.size() > 1 && path.back() == '/')
        path.pop_back();
    size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

} // namespace

void finish_sequence(Sequence& s) {
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i + 2 < s.positions.size(); i += 3)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], s.positions[i + a]);
            hi[a] = std::max(hi[a], s.positions[i + a]);
        }
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
        if (!(lo[a] <= hi[a])) lo[a] = hi[a] = 0; // no vertices
        s.bbox_min[a] = lo[a];
        s.bbox_max[a] = hi[a];
        d2 += double(hi[a] - lo[a]) * (hi[a] - lo[a]);
    }
    s.diagonal = d2 > 0 ? std::sqrt(d2) : 1.0;
    s.raw_bytes = s.positions.size() * sizeof(float) + s.indices.size() * sizeof(uint32_t);
}

std::shared_ptr<Sequence> load_input(const std::string& source, const LoadProgress& progress) {
    std::shared_ptr<Sequence> s;
    if (source == kSampleSource) {
        progress("generating", 0, 1);
        s = make_sample();
    } else {
        struct stat st;
        if (stat(source.c_str(), &st) != 0) throw InputError(source + ": no such file or folder");
        std::string ext = cli::extension_lower(source);
        if (S_ISDIR(st.st_mode)) {
            progress("reading OBJ frames", 0, 1);
            cli::Sequence in;
            try {
                in = cli::read_obj_sequence(source, /*quiet=*/true);
            } catch (const std::exception& e) {
                throw InputError(e.what());
            }
            s = std::make_shared<Sequence>();
            s->name = base_name(source);
            s->vertex_count = in.vertex_count;
            s->frame_count = in.frame_count;
            s->positions = std::move(in.positions);
            s->indices = std::move(in.indices);
        } else if (ext == ".glb" || ext == ".gltf") {
#ifdef HDMC_VIEW_HAVE_GLTF
            progress("reading glTF", 0, 1);
            s = load_gltf(source, base_name(source));
#else
            throw InputError(source +
                             ": glTF is not supported by this build of hdmc-view (it was built "
                             "without the hdmc_gltf library); open a folder of OBJ frames");
#endif
        } else if (ext == ".obj") {
            throw InputError(source + ": a single OBJ file is one frame; open the folder that "
                                      "holds the whole sequence");
        } else {
            throw InputError(source + ": not a folder of OBJ frames or a .glb/.gltf file");
        }
    }
    if (s->vertex_count == 0 || s->frame_count == 0)
        throw InputError(source + ": the sequence is empty");
    if (s->vertex_count > HDMC_MAX_VERTICES || s->frame_count > HDMC_MAX_FRAMES ||
        s->indices.size() / 3 > HDMC_MAX_TRIANGLES)
        throw InputError(source + ": larger than the HDMC format limits");
    for (uint32_t i : s->indices)
        if (i >= s->vertex_count) throw InputError(source + ": a face refers to a missing vertex");
    for (float v : s->positions)
        if (!std::isfinite(v)) throw InputError(source + ": a vertex position is not finite");
    finish_sequence(*s);
    progress("loaded", 1, 1);
    return s;
}

} // namespace hdmc::view
