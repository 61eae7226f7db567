// Commands on raw .hdmc streams and OBJ sequences: sample, encode, decode, info, eval (which
// also compares glTF files).

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>

#include "cli.h"
#include "commands.h"
#include "gltf_codec.h"

namespace hdmc::cli {

namespace {

bool is_gltf(const std::string& path) {
    std::string e = extension_lower(path);
    return e == ".glb" || e == ".gltf";
}

// Reads an OBJ folder, or decodes an .hdmc stream.
Sequence load_sequence(const std::string& path, bool quiet, size_t max_memory,
                       size_t* stream_bytes = nullptr) {
    if (is_directory(path)) return read_obj_sequence(path, quiet, max_memory);
    std::vector<uint8_t> stream = read_file(path, max_memory);
    if (stream_bytes) *stream_bytes = stream.size();
    return decode_stream(stream, path, max_memory);
}

json metrics_json(const hdmc_error_metrics& m) {
    return json{{"rms", m.rms},
                {"rms_coordinate", m.rms_coordinate},
                {"max_error", m.max_error},
                {"kg", m.kg},
                {"psnr", std::isfinite(m.psnr) ? json(m.psnr) : json(nullptr)},
                {"bbox_diagonal", m.bounding_box_diagonal}};
}

hdmc_error_metrics measure(const Sequence& a, const Sequence& b, const std::string& a_name,
                           const std::string& b_name) {
    if (a.vertex_count != b.vertex_count || a.frame_count != b.frame_count)
        throw Error(b_name + ": " + std::to_string(b.frame_count) + " frames x " +
                    std::to_string(b.vertex_count) + " vertices, but " + a_name + " has " +
                    std::to_string(a.frame_count) + " x " + std::to_string(a.vertex_count));
    hdmc_error_metrics m;
    hdmc_result r = hdmc_measure_error(&m, a.positions.data(), b.positions.data(), a.vertex_count,
                                       a.frame_count);
    if (r != HDMC_OK) throw Error(hdmc_result_message(r));
    return m;
}

// A .glb or .gltf by its first bytes (the "glTF" magic, or a JSON object), whatever its name.
bool gltf_content(const std::string& path) {
    if (is_directory(path)) return false;
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    unsigned char h[64];
    const size_t n = std::fread(h, 1, sizeof h, f);
    std::fclose(f);
    if (n >= 4 && std::memcmp(h, "glTF", 4) == 0) return true;
    size_t i = n >= 3 && h[0] == 0xef && h[1] == 0xbb && h[2] == 0xbf ? 3 : 0; // UTF-8 BOM
    while (i < n && std::isspace(h[i]))
        ++i;
    return i < n && h[i] == '{';
}

// eval of two glTF files: each morph primitive of ORIGINAL against the one at the same mesh and
// primitive index in DECODED, frame 0 = the base, frame k = base + target k - 1 (what a player
// shows with one-hot weights). Positions as for OBJ sequences; NORMAL as the angle between the
// two normals shown (gltf::degrees_between, as `hdmc encode` reports it).
int eval_gltf(const Args& args, size_t max_memory) {
    const std::string& an = args.positional[0];
    const std::string& bn = args.positional[1];
    for (const std::string* p : {&an, &bn})
        if (!gltf_content(*p))
            throw Error(*p + ": not a glTF file (" + (p == &an ? bn : an) +
                        " is one; eval compares glTF with glTF)");
    gltf::Limits limits;
    limits.max_memory = max_memory;
    limits.allow_outside_folder = args.flags.count(kOutsideFolderOption.name) > 0;
    gltf::MorphDocument a, b;
    try {
        a = gltf::load_morph_document(an, true, limits);
        b = gltf::load_morph_document(bn, true, limits);
    } catch (const gltf::Error& e) {
        throw Error(e.what());
    }
    if (a.primitives.empty()) throw Error(an + ": no mesh primitive with morph targets");
    if (b.primitives.size() != a.primitives.size())
        throw Error(bn + ": " + std::to_string(b.primitives.size()) +
                    " primitives with morph targets, " + an + " has " +
                    std::to_string(a.primitives.size()));
    json prims = json::array();
    double sum_sq = 0, max_error = 0, deg_sum = 0, deg_max = 0;
    size_t samples = 0, deg_samples = 0, vertex_frames = 0;
    bool any_normals = false;
    std::string text;
    for (const gltf::MorphPrimitive& pa : a.primitives) {
        const gltf::MorphPrimitive* found = nullptr;
        for (const gltf::MorphPrimitive& q : b.primitives)
            if (q.mesh == pa.mesh && q.primitive == pa.primitive) found = &q;
        if (!found)
            throw Error(bn + ": " + pa.where + " has no morph targets (it has in " + an + ")");
        const gltf::MorphPrimitive& pb = *found;
        bool identity = true;
        std::vector<uint32_t> map;
        try {
            map = gltf::match_vertices(pa, pb, &identity);
        } catch (const gltf::Error& e) {
            throw Error(bn + ": " + e.what());
        }
        // V decoded vertices (a Draco base may split some of the original's na / 3).
        const size_t V = pb.vertex_count, F = pa.target_count + 1, n = V * 3,
                     na = pa.vertex_count * 3;
        // Decoded vertex i against the original vertex it shows.
        std::vector<float> fa(F * n), fb(F * n);
        for (size_t f = 0; f < F; ++f)
            for (size_t i = 0; i < V; ++i)
                for (size_t c = 0; c < 3; ++c) {
                    const size_t ka = map[i] * 3 + c, kb = i * 3 + c;
                    fa[f * n + kb] = f ? pa.base[ka] + pa.targets[(f - 1) * na + ka] : pa.base[ka];
                    fb[f * n + kb] = f ? pb.base[kb] + pb.targets[(f - 1) * n + kb] : pb.base[kb];
                }
        hdmc_error_metrics m;
        hdmc_result r = hdmc_measure_error(&m, fa.data(), fb.data(), V, F);
        if (r != HDMC_OK) throw Error(bn + ": " + pa.where + ": " + hdmc_result_message(r));
        sum_sq += m.rms * m.rms * double(V * F);
        samples += V * F;
        max_error = std::max(max_error, m.max_error);
        vertex_frames += V * F;
        json pj{{"primitive", pa.where},
                {"vertices", V},
                {"original_vertices", pa.vertex_count},
                {"targets", pa.target_count},
                {"frames", F},
                {"vertex_order", identity ? "same" : "matched"}};
        pj.update(metrics_json(m));
        const std::string matched =
            identity ? ""
            : V == pa.vertex_count
                ? " (vertices matched)"
                : " (matched to the original's " + std::to_string(pa.vertex_count) + ")";
        char line[512];
        std::snprintf(line, sizeof line,
                      "%s: %zu frames x %zu vertices%s: RMS %.6g  (per coordinate %.6g)  max "
                      "%.6g  KG %.4f  PSNR %.2f dB",
                      pa.where.c_str(), F, V, matched.c_str(), m.rms, m.rms_coordinate, m.max_error,
                      m.kg, m.psnr);
        text += line;
        // Normals as each player shows them: base + delta, a target without NORMAL showing the
        // base (so dropped targets count with their visual cost).
        const bool normals = pa.normals.size() == na && pb.normals.size() == n &&
                             (!pa.normal_targets.empty() || !pb.normal_targets.empty());
        if (normals) {
            double sum = 0, worst = 0;
            size_t count = 0;
            for (size_t f = 0; f < F; ++f)
                for (size_t i = 0; i < V; ++i) {
                    float ua[3], nb[3];
                    for (size_t c = 0; c < 3; ++c) {
                        const size_t ka = map[i] * 3 + c, kb = i * 3 + c;
                        ua[c] = f && !pa.normal_targets.empty()
                                    ? pa.normals[ka] + pa.normal_targets[(f - 1) * na + ka]
                                    : pa.normals[ka];
                        nb[c] = f && !pb.normal_targets.empty()
                                    ? pb.normals[kb] + pb.normal_targets[(f - 1) * n + kb]
                                    : pb.normals[kb];
                    }
                    const double deg = gltf::degrees_between(ua, nb);
                    if (deg < 0) continue; // no direction to compare
                    sum += deg;
                    worst = std::max(worst, deg);
                    ++count;
                }
            const double mean = count ? sum / double(count) : 0;
            pj["normals"] = json{{"mean_degrees", mean},
                                 {"max_degrees", worst},
                                 {"samples", count},
                                 {"original_targets", !pa.normal_targets.empty()},
                                 {"decoded_targets", !pb.normal_targets.empty()}};
            deg_sum += sum;
            deg_samples += count;
            deg_max = std::max(deg_max, worst);
            any_normals = true;
            std::snprintf(line, sizeof line, "; NORMAL angle mean %.4g, max %.4g degrees%s", mean,
                          worst,
                          pb.normal_targets.empty() ? " (decoded shows the base normals)" : "");
            text += line;
        } else {
            pj["normals"] = nullptr;
        }
        text += "\n";
        prims.push_back(pj);
    }
    size_t bytes = 0;
    if (args.has("bytes"))
        bytes = args.count("bytes", 0, 1, 0xffffffffu);
    else if (struct stat st; stat(bn.c_str(), &st) == 0)
        bytes = size_t(st.st_size); // the whole decoded file, base and JSON included
    const double rms = samples ? std::sqrt(sum_sq / double(samples)) : 0;
    const double bpvf = 8.0 * double(bytes) / double(std::max<size_t>(vertex_frames, 1));
    json j{{"original", an},
           {"decoded", bn},
           {"gltf", true},
           {"rms", rms},
           {"max_error", max_error},
           {"mean_degrees",
            any_normals ? json(deg_samples ? deg_sum / double(deg_samples) : 0.0) : json(nullptr)},
           {"max_degrees", any_normals ? json(deg_max) : json(nullptr)},
           {"bytes", bytes},
           {"bpvf", bpvf},
           {"primitives", prims}};
    if (args.json) {
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::fputs(text.c_str(), stdout);
    if (prims.size() > 1) {
        std::printf("all %zu primitives: RMS %.6g  max %.6g", prims.size(), rms, max_error);
        if (any_normals)
            std::printf("; NORMAL angle mean %.4g, max %.4g degrees",
                        deg_samples ? deg_sum / double(deg_samples) : 0.0, deg_max);
        std::printf("\n");
    }
    std::printf("%zu bytes  %.3f bits per vertex and frame (the whole file)\n", bytes, bpvf);
    return 0;
}

} // namespace

// ------------------------------------------------------------------------------------------------

int cmd_sample(int argc, char** argv) {
    CommandSpec spec{"sample",
                     "OUT_DIR [--frames N] [--rings N] [--segments N]",
                     "Writes the built-in sample, a closed tube that twists and waves, as an OBJ "
                     "sequence 1.obj ... N.obj in OUT_DIR (created if missing; an existing one "
                     "is treated as decode treats it).",
                     {{"frames", "N", "number of frames (default 120)"},
                      {"rings", "N", "rings of vertices along the tube (default 48)"},
                      {"segments", "N", "vertices around each ring (default 64)"}},
                     1,
                     1};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    uint32_t frames = args.count("frames", 120, 1, 100000);
    uint32_t rings = args.count("rings", 48, 2, 4096);
    uint32_t segments = args.count("segments", 64, 3, 4096);
    Sequence s;
    s.vertex_count = hdmc_sample_vertex_count(rings, segments);
    s.frame_count = frames;
    s.positions.resize(s.vertex_count * 3 * frames);
    s.indices.resize(hdmc_sample_triangle_count(rings, segments) * 3);
    hdmc_generate_sample(s.positions.data(), s.indices.data(), rings, segments, frames);
    write_obj_sequence(args.positional[0], s, args.json);
    if (args.json) {
        std::printf("%s\n", json{{"out", args.positional[0]},
                                 {"frames", frames},
                                 {"vertices", s.vertex_count},
                                 {"triangles", s.indices.size() / 3}}
                                .dump(2)
                                .c_str());
    } else {
        std::printf("wrote %u frames of %zu vertices, %zu triangles to %s\n", frames,
                    s.vertex_count, s.indices.size() / 3, args.positional[0].c_str());
    }
    return 0;
}

int cmd_encode(int argc, char** argv) {
    if (argc >= 1 && is_gltf(argv[0])) return cmd_encode_gltf(argc, argv);
    std::vector<OptionSpec> options = kEncodeOptions;
    options.insert(options.end(), kRateOptions.begin(), kRateOptions.end());
    options.push_back(kMaxMemoryOption);
    CommandSpec spec{"encode",
                     "FRAMES_DIR OUT.hdmc [options]   (or IN.glb OUT.glb, see below)",
                     "Compresses a folder of OBJ frames (natural order, constant faces) into one "
                     "HDMC stream. With a .glb/.gltf input it compresses the file's morph targets "
                     "(EXT_hdmc_morph_compression) instead. --rms, --bitrate or --size (instead of "
                     "--step) choose the step by bisection on log(step), within 0.5 %, which "
                     "assumes error and size are monotone in the step (nearly, not strictly, "
                     "true); the values reached are reported.",
                     options,
                     2,
                     2};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    hdmc_encode_options o = encode_options_from(args, 1.0); // option errors before any reading
    RateTarget target = rate_target_from(args);
    Sequence s = read_obj_sequence(args.positional[0], args.json, max_memory_from(args));
    check_encodable(s, o, args.has("step"), args.positional[0]);
    double diagonal = bounding_box_diagonal(s);
    double default_step = diagonal > 0 ? diagonal / 1000 : 1e-3;
    if (!args.has("step")) o.step = default_step;

    std::vector<uint8_t> stream(
        hdmc_encode_bound(s.vertex_count, s.frame_count, s.indices.size() / 3));
    std::vector<float> recon(s.positions.size());
    size_t written = 0;
    double seconds = 0;
    hdmc_error_metrics m{};
    // The encoder's reconstruction is exactly what a decoder outputs (tested), so the error
    // measured is that of the stream, with no decode.
    auto encode = [&](const hdmc_encode_options& c) {
        double t0 = now_seconds();
        hdmc_result r = hdmc_encode(stream.data(), stream.size(), &written, s.positions.data(),
                                    s.vertex_count, s.frame_count, s.indices.data(),
                                    s.indices.size() / 3, &c, recon.data(), nullptr);
        seconds = now_seconds() - t0;
        if (r != HDMC_OK) throw Error(args.positional[0] + ": " + hdmc_result_message(r));
        hdmc_measure_error(&m, s.positions.data(), recon.data(), s.vertex_count, s.frame_count);
    };

    RateResult rate;
    if (target) {
        std::vector<uint8_t> kept_stream;
        hdmc_error_metrics kept_metrics{};
        double kept_seconds = 0;
        RateSearch search;
        search.target = target;
        search.default_step = default_step;
        search.max_abs = max_abs_coordinate(s.positions);
        search.vertex_count = s.vertex_count;
        search.quiet = args.json;
        search.encode = [&](double step) {
            hdmc_encode_options c = o;
            c.step = step;
            encode(c);
            return RateTrial{step, m.rms,
                             hdmc_bits_per_vertex_frame(written, s.vertex_count, s.frame_count),
                             written};
        };
        search.keep = [&]() {
            kept_stream.assign(stream.begin(), stream.begin() + long(written));
            kept_metrics = m;
            kept_seconds = seconds;
        };
        rate = search_step(search);
        stream = std::move(kept_stream);
        written = stream.size();
        m = kept_metrics;
        seconds = kept_seconds;
        o.step = rate.chosen.step;
    } else {
        Progress progress("encoding", s.frame_count, args.json);
        o.progress = &Progress::callback;
        o.progress_user = &progress;
        encode(o);
        progress.finish();
    }
    write_file_atomic(args.positional[1], stream.data(), written);

    size_t raw = raw_bytes(s);
    double bpvf = hdmc_bits_per_vertex_frame(written, s.vertex_count, s.frame_count);
    if (args.json) {
        json j{{"input", args.positional[0]},
               {"output", args.positional[1]},
               {"frames", s.frame_count},
               {"vertices", s.vertex_count},
               {"triangles", s.indices.size() / 3},
               {"structure", hdmc_structure_name(o.structure)},
               {"step", o.step},
               {"raw_bytes", raw},
               {"bytes", written},
               {"ratio", double(raw) / double(written)},
               {"bpvf", bpvf},
               {"encode_seconds", seconds}};
        j.update(metrics_json(m));
        if (target) j["rate_control"] = rate_json(target, rate);
        std::printf("%s\n", j.dump(2).c_str());
    } else {
        std::printf("%s: %zu frames x %zu vertices, %s, step %.6g: %zu -> %zu bytes (%.1f:1), "
                    "%.3f bpvf, RMS %.6g, KG %.4f\n",
                    args.positional[1].c_str(), s.frame_count, s.vertex_count,
                    hdmc_structure_name(o.structure), o.step, raw, written,
                    double(raw) / double(written), bpvf, m.rms, m.kg);
        if (target) print_rate_summary(target, rate);
    }
    return 0;
}

int cmd_decode(int argc, char** argv) {
    if (argc >= 1 && is_gltf(argv[0])) return cmd_decode_gltf(argc, argv);
    CommandSpec spec{"decode",
                     "IN.hdmc OUT_DIR   (or IN.glb OUT.glb)",
                     "Decompresses an HDMC stream into OBJ frames 1.obj ... F.obj in the original "
                     "vertex order. Nothing is written unless the whole stream decodes: the "
                     "frames appear together, and folders created for them are removed on "
                     "failure. In an existing OUT_DIR other files are kept, frames beyond F (an "
                     "earlier longer run's) are removed, and any other .obj file refuses the run. "
                     "With a .glb/.gltf input it writes a plain glTF with float morph targets.",
                     {kMaxMemoryOption},
                     2,
                     2};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    const size_t max_memory = max_memory_from(args);
    std::vector<uint8_t> stream = read_file(args.positional[0], max_memory);
    double t0 = now_seconds();
    Sequence s = decode_stream(stream, args.positional[0], max_memory);
    double seconds = now_seconds() - t0;
    write_obj_sequence(args.positional[1], s, args.json);
    if (args.json) {
        std::printf("%s\n", json{{"input", args.positional[0]},
                                 {"output", args.positional[1]},
                                 {"frames", s.frame_count},
                                 {"vertices", s.vertex_count},
                                 {"decode_seconds", seconds}}
                                .dump(2)
                                .c_str());
    } else {
        std::printf("%s: %zu frames x %zu vertices decoded in %.3f s into %s\n",
                    args.positional[0].c_str(), s.frame_count, s.vertex_count, seconds,
                    args.positional[1].c_str());
    }
    return 0;
}

int cmd_info(int argc, char** argv) {
    if (argc >= 1 && is_gltf(argv[0])) return cmd_info_gltf(argc, argv);
    CommandSpec spec{"info",
                     "FILE.hdmc [--json]   (or FILE.glb)",
                     "Describes a stream: header fields, block sizes, and per frame its type, "
                     "references and packet payload bytes. Decodes every frame (without "
                     "writing them), so it refuses what decode refuses and takes about as long, "
                     "within the same --max-memory. With a "
                     ".glb/.gltf: the primitives with morph targets, each stream's structure, "
                     "step and bytes, NORMAL / TANGENT streams included (hdmc info FILE.glb "
                     "--help). Errors need the original: RMS and angular error (degrees): see "
                     "hdmc eval.",
                     {kMaxMemoryOption},
                     1,
                     1};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    const size_t max_memory = max_memory_from(args);
    std::vector<uint8_t> stream = read_file(args.positional[0], max_memory);
    // Every frame is decoded, as decode does (one frame held at a time), so that info refuses
    // exactly the streams decode refuses, payloads that do not decode included: the packet
    // framing alone cannot tell. The budget is decode's too, decoded frames counted though
    // info does not keep them, because it is also what bounds the time (a frame costs O(V) for
    // a few bytes of stream). Measured: 300 frames x 32 770 vertices (1.1 MB) in 1.1 s.
    const hdmc_stream_info info = open_stream(stream, args.positional[0], max_memory, nullptr);
    json frames = json::array();
    for (const hdmc_frame_info& fi :
         decode_frames(stream, args.positional[0], max_memory, nullptr)) {
        json refs = json::array();
        for (uint32_t i = 0; i < fi.reference_count; ++i)
            refs.push_back(fi.references[i]);
        frames.push_back(json{{"index", fi.index},
                              {"coding_order", fi.coding_order},
                              {"type", hdmc_frame_type_name(fi.type)},
                              {"refs", refs},
                              {"bytes", fi.payload_bytes}});
    }
    json j{
        {"file", args.positional[0]},
        {"version", info.version},
        {"mode", info.mode == HDMC_MODE_BEST ? "best" : "paper"},
        {"vertices", info.vertex_count},
        {"frames", info.frame_count},
        {"triangles", info.triangle_count},
        {"step", info.step},
        {"structure", hdmc_structure_name(info.structure)},
        {"b_frames", info.b_frames},
        {"ltr_period", info.ltr_period},
        {"predictor", info.predictor == HDMC_PREDICTOR_FIRST_ORDER ? "first" : "zero"},
        {"k_source", info.k_source == HDMC_K_FROM_VALUES ? "values" : "indices"},
        {"bipred", info.bipred == HDMC_BIPRED_DISTANCE ? "distance" : "average"},
        {"separate_remainder_model", info.separate_remainder_model != 0},
        {"total_bytes", info.total_bytes},
        {"header_bytes", info.header_bytes},
        {"connectivity_bytes", info.connectivity_bytes},
        {"bpvf", hdmc_bits_per_vertex_frame(info.total_bytes, info.vertex_count, info.frame_count)},
        {"frames_detail", frames}};
    if (args.json) {
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("%s: HDMC v%u, %s, %u frames x %u vertices, %u triangles, step %.6g\n",
                args.positional[0].c_str(), info.version, hdmc_structure_name(info.structure),
                info.frame_count, info.vertex_count, info.triangle_count, info.step);
    std::printf("  %zu bytes: header %zu, connectivity %zu, frames %zu (%.3f bpvf)\n",
                info.total_bytes, info.header_bytes, info.connectivity_bytes,
                info.total_bytes - info.header_bytes - info.connectivity_bytes,
                hdmc_bits_per_vertex_frame(info.total_bytes, info.vertex_count, info.frame_count));
    std::printf("  frame  type  refs       bytes\n");
    for (const json& f : frames) {
        std::string refs;
        for (const json& r : f["refs"])
            refs += (refs.empty() ? "" : ",") + std::to_string(int(r));
        std::printf("  %5d  %-4s  %-9s  %6d\n", int(f["index"]), std::string(f["type"]).c_str(),
                    refs.c_str(), int(f["bytes"]));
    }
    return 0;
}

int cmd_eval(int argc, char** argv) {
    CommandSpec spec{
        "eval",
        "ORIGINAL DECODED [--bytes N]",
        "Measures the error of DECODED against ORIGINAL. Each is a folder of OBJ "
        "frames or an .hdmc stream (decoded first), or both are glTF files (.glb/.gltf, "
        "recognised by content; compressed ones are decoded). RMS is the square root of the "
        "mean over frames and vertices of the squared Euclidean vertex error; "
        "rms_coordinate is the same per coordinate (RMS / sqrt 3); KG is the "
        "Karni-Gotsman error; bpvf counts the .hdmc file (or --bytes). glTF: per primitive "
        "with morph targets (matched by mesh and primitive index), over frame 0 = the base and "
        "frame k = base + target k - 1; when the primitives have NORMAL targets, also the angle "
        "between the original's and the decoded normals (base + delta, as a player shows them, "
        "zero-length ones skipped), mean and max degrees over every frame and vertex, as "
        "`hdmc encode` reports it over the targets; a decoded base coded with Draco (which "
        "renumbers vertices and may split some) is matched point by point to the nearest "
        "original vertex (an error when a point lies farther than 1/16 of the original's "
        "diagonal from every vertex, or when the points lie too evenly about the vertices to "
        "be told apart in n log n search steps), and the error is over the decoded points; "
        "other vertex or target counts that differ are an error; bpvf counts the whole decoded "
        "file.",
        {{"bytes", "N", "compressed size for bpvf when DECODED is not a stream"},
         {kMaxMemoryOption.name, kMaxMemoryOption.value,
          "memory budget for each input (e.g. 512M, 2G; default 1G, 0 = no limit)"},
         kOutsideFolderOption},
        2,
        2};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    const size_t max_memory = max_memory_from(args);
    if (gltf_content(args.positional[0]) || gltf_content(args.positional[1]))
        return eval_gltf(args, max_memory);
    Sequence a = load_sequence(args.positional[0], true, max_memory);
    size_t bytes = 0;
    Sequence b = load_sequence(args.positional[1], true, max_memory, &bytes);
    if (args.has("bytes")) bytes = args.count("bytes", 0, 1, 0xffffffffu);
    hdmc_error_metrics m = measure(a, b, args.positional[0], args.positional[1]);
    json j{{"original", args.positional[0]},
           {"decoded", args.positional[1]},
           {"frames", a.frame_count},
           {"vertices", a.vertex_count}};
    j.update(metrics_json(m));
    double bpvf = bytes ? hdmc_bits_per_vertex_frame(bytes, a.vertex_count, a.frame_count) : NAN;
    j["bytes"] = bytes ? json(bytes) : json(nullptr);
    j["bpvf"] = bytes ? json(bpvf) : json(nullptr);
    if (bytes) j["ratio"] = double(raw_bytes(a)) / double(bytes);
    if (args.json) {
        std::printf("%s\n", j.dump(2).c_str());
    } else {
        std::printf("RMS %.6g  (per coordinate %.6g)  max %.6g  KG %.4f  PSNR %.2f dB", m.rms,
                    m.rms_coordinate, m.max_error, m.kg, m.psnr);
        if (bytes)
            std::printf("  %zu bytes  %.3f bpvf  ratio %.1f:1", bytes, bpvf,
                        double(raw_bytes(a)) / double(bytes));
        std::printf("\n");
    }
    return 0;
}

} // namespace hdmc::cli
