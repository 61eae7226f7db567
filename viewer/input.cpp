// hdmc-view: loading inputs into a Sequence (see input.h).

#include "input.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <dirent.h>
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
    s.centres.assign(s.frame_count * 3, 0.0f);
    s.frame_radius = 0;
    for (size_t f = 0; f < s.frame_count && s.vertex_count; ++f) {
        float flo[3] = {INFINITY, INFINITY, INFINITY}, fhi[3] = {-INFINITY, -INFINITY, -INFINITY};
        const float* p = s.frame(f);
        for (size_t i = 0; i < s.vertex_count * 3; i += 3)
            for (int a = 0; a < 3; ++a) {
                flo[a] = std::min(flo[a], p[i + a]);
                fhi[a] = std::max(fhi[a], p[i + a]);
            }
        double r2 = 0;
        for (int a = 0; a < 3; ++a) {
            s.centres[f * 3 + a] = 0.5f * (flo[a] + fhi[a]);
            r2 += 0.25 * double(fhi[a] - flo[a]) * (fhi[a] - flo[a]);
        }
        s.frame_radius = std::max(s.frame_radius, float(std::sqrt(r2)));
    }
    s.raw_bytes = s.positions.size() * sizeof(float) + s.indices.size() * sizeof(uint32_t);
}

namespace {

enum class FileKind { Unknown, Glb, GltfJson, Hdmc };

// What a file is, from its first bytes: users rename files and drop them without extensions.
FileKind sniff(const std::string& path, std::string& head_text) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw InputError(path + ": cannot open (" + std::strerror(errno) + ")");
    unsigned char head[64];
    const size_t n = std::fread(head, 1, sizeof head, f);
    std::fclose(f);
    for (size_t i = 0; i < std::min<size_t>(n, 8); ++i)
        head_text += std::isprint(head[i]) ? char(head[i]) : '.';
    if (n >= 4 && std::memcmp(head, "glTF", 4) == 0) return FileKind::Glb;
    if (n >= 4 && std::memcmp(head, "HDMC", 4) == 0) return FileKind::Hdmc;
    size_t i = 0;
    if (n >= 3 && head[0] == 0xef && head[1] == 0xbb && head[2] == 0xbf) i = 3; // UTF-8 BOM
    while (i < n && std::isspace(head[i]))
        ++i;
    if (i < n && head[i] == '{') return FileKind::GltfJson;
    return FileKind::Unknown;
}

// The first line of a message, shortened: parsers' messages can run over many lines.
std::string one_line(std::string text) {
    size_t nl = text.find_first_of("\r\n");
    if (nl != std::string::npos) text = text.substr(0, nl);
    if (text.size() > 240) text = text.substr(0, 240) + " ...";
    return text;
}

std::shared_ptr<Sequence> read_obj_folder(const std::string& dir, const LoadProgress& progress) {
    size_t files = 0;
    if (DIR* d = opendir(dir.c_str())) {
        while (dirent* e = readdir(d))
            files += cli::extension_lower(e->d_name) == ".obj";
        closedir(d);
    }
    const std::string label = "reading " + std::to_string(files) + " OBJ files";
    progress(label.c_str(), 0, 0); // the reader reports no progress of its own
    cli::Sequence in;
    try {
        in = cli::read_obj_sequence(dir, /*quiet=*/true);
    } catch (const std::exception& e) {
        throw InputError(one_line(e.what()));
    }
    auto s = std::make_shared<Sequence>();
    s->name = base_name(dir);
    s->vertex_count = in.vertex_count;
    s->frame_count = in.frame_count;
    s->positions = std::move(in.positions);
    s->indices = std::move(in.indices);
    return s;
}

} // namespace

#ifndef HDMC_VIEW_HAVE_GLTF
size_t normal_angles(const float*, const float*, size_t, float*, double&, double&) {
    return 0; // normals come only from glTF, which this build cannot read
}
#endif

std::shared_ptr<Sequence> load_input(const std::string& source, const std::string& original_dir,
                                     const LoadProgress& progress) {
    std::shared_ptr<Sequence> s;
    std::shared_ptr<Sequence> original;
    std::string original_gltf; // --original FILE.glb (glTF inputs only)
    auto need_original = [&](bool gltf_input) {
        if (original_dir.empty() || original || !original_gltf.empty()) return;
        struct stat st;
        if (stat(original_dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
            original = read_obj_folder(original_dir, progress);
            return;
        }
        std::string head;
        FileKind kind =
            stat(original_dir.c_str(), &st) == 0 ? sniff(original_dir, head) : FileKind::Unknown;
        if (kind != FileKind::Glb && kind != FileKind::GltfJson)
            throw InputError("--original " + original_dir +
                             ": not a folder of OBJ frames or a glTF file");
        if (!gltf_input)
            throw InputError("--original " + original_dir +
                             ": a glTF original is for a glTF input; give a .hdmc stream the "
                             "folder of OBJ frames it was made from");
        original_gltf = original_dir;
    };
    if (source == kSampleSource) {
        progress("generating", 0, 0);
        s = make_sample();
    } else {
        struct stat st;
        if (stat(source.c_str(), &st) != 0) throw InputError(source + ": no such file or folder");
        const std::string ext = cli::extension_lower(source);
        std::string head;
        const FileKind kind = S_ISDIR(st.st_mode) ? FileKind::Unknown : sniff(source, head);
        if (S_ISDIR(st.st_mode)) {
            s = read_obj_folder(source, progress);
        } else if (kind == FileKind::Hdmc) {
            need_original(false);
            progress("decoding the stream", 0, 0);
            s = load_hdmc(source, base_name(source), original.get());
        } else if (kind == FileKind::Glb || kind == FileKind::GltfJson) {
#ifdef HDMC_VIEW_HAVE_GLTF
            need_original(true);
            progress("reading glTF", 0, 0);
            try {
                s = load_gltf(source, base_name(source), original.get(), original_gltf);
            } catch (const InputError& e) {
                throw InputError(one_line(e.what()));
            }
#else
            throw InputError(source +
                             ": glTF is not supported by this build of hdmc-view (it was built "
                             "without the hdmc_gltf library); open a folder of OBJ frames");
#endif
        } else if (ext == ".glb" || ext == ".gltf") {
            throw InputError(source + ": not a glTF file (it starts with \"" + head +
                             "\"; a .glb starts with \"glTF\", a .gltf is JSON)");
        } else if (ext == ".hdmc") {
            throw InputError(source + ": not an HDMC stream (it starts with \"" + head +
                             "\", a stream with \"HDMC\")");
        } else if (ext == ".obj") {
            throw InputError(source + ": a single OBJ file is one frame; open the folder that "
                                      "holds the whole sequence");
        } else {
            throw InputError(source + ": not a folder of OBJ frames, a glTF file or an HDMC "
                                      "stream");
        }
    }
    if (!original_dir.empty() && !s->stored)
        throw InputError("--original " + original_dir + ": " + source +
                         " holds no stored stream; its frames are the original already");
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
