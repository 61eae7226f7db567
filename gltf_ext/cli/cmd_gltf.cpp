// glTF commands (EXT_hdmc_morph_compression): encode/decode/info on .glb/.gltf, convert (OBJ
// sequence -> mesh-cache glTF) and compare-iframe (HDMC intra coding vs Draco).

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>

#include "cli.h"
#include "commands.h"
#include "gltf_codec.h"

namespace hdmc::cli {

namespace {

bool is_glb(const std::string& path) {
    return extension_lower(path) == ".glb";
}

void check_gltf_output(const std::string& path) {
    std::string e = extension_lower(path);
    if (e != ".glb" && e != ".gltf") throw Error(path + ": output must end in .glb or .gltf", 2);
}

// Progress whose total is only known once the library starts reporting.
struct LazyProgress {
    bool quiet;
    std::unique_ptr<Progress> bar;
    static int callback(void* self, size_t done, size_t total) {
        LazyProgress* p = static_cast<LazyProgress*>(self);
        if (!p->bar) p->bar.reset(new Progress("encoding", total, p->quiet));
        p->bar->update(done);
        return 1;
    }
    void finish() {
        if (bar) bar->finish();
    }
};

std::vector<OptionSpec> gltf_encode_options() {
    std::vector<OptionSpec> o = kEncodeOptions;
    o[0].help = "quantizer step (default: per mesh, bounding-box diagonal of all frames / 1000)";
    o[1].help = "prediction structure: ipp, ibp, ltr, hmocc (default: try all, keep the smallest)";
    o.push_back({"draco-base", nullptr,
                 "every base with KHR_draco_mesh_compression (default: every primitive "
                 "takes its positions and triangles from its HDMC stream, and its other attributes "
                 "go with EXT_meshopt_compression)"});
    o.push_back({"no-meshopt", nullptr,
                 "no EXT_meshopt_compression: a primitive with attributes besides POSITION gets a "
                 "Draco base (which repeats frame 0 and the triangles of its stream) and the rest "
                 "of the scene stays as it is"});
    o.push_back({"coarse-base", nullptr,
                 "a primitive's stream supplies its base positions at the stream's step (default: "
                 "when that is coarser than the scene's 14-bit position grid, the base stays the "
                 "file's, coded with EXT_meshopt_compression)"});
    o.push_back({"morph-only", nullptr,
                 "compress the primitives with morph targets only (default: also every other "
                 "mesh, skin and animation, with EXT_meshopt_compression at gltfpack's default "
                 "precisions or finer)"});
    // The defaults from their one home (option specs hold C strings: these live on).
    const gltf::ScenePrecision p;
    static const std::string attribute_help =
        "EXT_meshopt_compression: grid bits of texture coordinates and colors over their extent "
        "(default " +
        std::to_string(p.texcoord_bits) + " and " + std::to_string(p.color_bits) + ")";
    static const std::string normal_help =
        "EXT_meshopt_compression: bits of normals and tangents (default and at most " +
        std::to_string(p.normal_bits) + ")";
    o.push_back({"attribute-bits", "N", attribute_help.c_str()});
    o.push_back({"normal-bits", "N", normal_help.c_str()});
    o.push_back({"raw-base", nullptr, "keep the base mesh as plain data (runtimes without Draco)"});
    o.push_back({"draco-bits", "N", "Draco base: position quantisation bits (default 14)"});
    o.push_back({"fallback", nullptr,
                 "keep plain (decoded) target data: files play without the extension"});
    o.push_back({"normals", "MODE",
                 "NORMAL and TANGENT targets: compress (default: one HDMC stream each), keep "
                 "(plain), drop (players then shade every frame with the base's normals)"});
    o.push_back({"normal-step", "S",
                 "quantizer step of normal streams, in unit-normal units (default 1/128: each "
                 "coordinate within 0.8 S; 0.26 degrees mean, 0.85 max on Blender exports)"});
    // kRateOptions' names, with what they measure in a glTF file.
    o.push_back({"rms", "R",
                 "rate control: the largest step (one for all primitives) whose RMS over the "
                 "target frames is <= R"});
    o.push_back({"bitrate", "B",
                 "rate control: the smallest step whose HDMC streams are <= B bits/vertex/frame "
                 "(frames: base + targets)"});
    o.push_back({"size", "BYTES", "rate control: the smallest step whose output file is <= BYTES"});
    o.push_back(kMaxMemoryOption);
    o.push_back(kOutsideFolderOption);
    return o;
}

gltf::Limits limits_from(const Args& args) {
    gltf::Limits l;
    l.max_memory = max_memory_from(args);
    l.allow_outside_folder = args.flags.count(kOutsideFolderOption.name) > 0;
    return l;
}

gltf::EncodeOptions gltf_options_from(const Args& args) {
    gltf::EncodeOptions o;
    o.codec = encode_options_from(args, 1.0);
    o.step = args.has("step") ? o.codec.step : 0;
    o.auto_structure = !args.has("structure");
    o.draco_base = args.flags.count("raw-base") == 0;
    o.base_in_stream = args.flags.count("draco-base") == 0;
    if (!o.draco_base && !o.base_in_stream)
        throw Error("--raw-base and --draco-base are mutually exclusive", 2);
    o.draco_position_bits = int(args.count("draco-bits", 14, 1, 30));
    o.meshopt_attributes = args.flags.count("no-meshopt") == 0;
    o.scene = args.flags.count("morph-only") == 0;
    o.fine_base = args.flags.count("coarse-base") == 0;
    gltf::ScenePrecision& p = o.scene_precision;
    if (args.has("attribute-bits"))
        p.texcoord_bits = p.color_bits = int(args.count("attribute-bits", p.texcoord_bits, 1, 16));
    p.normal_bits = int(args.count("normal-bits", p.normal_bits, 2, 8));
    o.fallback = args.flags.count("fallback") > 0;
    std::string normals = args.get("normals", "compress");
    if (normals == "compress")
        o.normals = gltf::TargetAttributes::compress;
    else if (normals == "keep")
        o.normals = gltf::TargetAttributes::keep;
    else if (normals == "drop")
        o.normals = gltf::TargetAttributes::drop;
    else
        throw Error("--normals " + normals + ": expected compress, keep or drop", 2);
    o.normal_step = args.number("normal-step", 1.0 / 128);
    if (!(o.normal_step > 1e-7 && o.normal_step <= 1))
        throw Error("--normal-step must be in (1e-7, 1]", 2);
    o.quiet = args.json;
    o.limits = limits_from(args);
    return o;
}

// Runs the search of --rms / --bitrate / --size over whole glTF encodes: one step for every
// primitive, the RMS of what a player shows (the report's), the size of the output file.
gltf::Output encode_to_target(const RateTarget& target, const gltf::EncodeOptions& options,
                              double default_step, double max_abs, size_t vertex_count,
                              const std::function<gltf::Output(const gltf::EncodeOptions&)>& run,
                              RateResult& result) {
    gltf::Output out, kept;
    RateSearch search;
    search.target = target;
    search.default_step = default_step;
    search.max_abs = max_abs;
    search.vertex_count = vertex_count;
    search.quiet = options.quiet;
    search.encode = [&](double step) {
        gltf::EncodeOptions o = options;
        o.step = step;
        o.quiet = true;
        o.codec.progress = nullptr;
        try {
            out = run(o);
        } catch (const gltf::Error& e) {
            throw Error(e.what());
        }
        if (out.report.primitives.empty())
            throw Error("no POSITION morph targets to compress, so no step to choose");
        size_t stream_bytes = 0;
        double vertex_frames = 0;
        for (const gltf::PrimitiveReport& p : out.report.primitives) {
            stream_bytes += p.stream_bytes;
            vertex_frames += double(p.vertices) * double(p.targets + 1);
        }
        return RateTrial{step, out.report.rms, 8.0 * double(stream_bytes) / vertex_frames,
                         out.bytes.size()};
    };
    search.keep = [&]() { kept = std::move(out); };
    result = search_step(search);
    return kept;
}

json attributes_json(const gltf::PrimitiveReport& p) {
    json a = json::array();
    for (const auto& at : p.attributes)
        a.push_back(json{{"attribute", at.name},
                         {"step", at.step},
                         {"bytes", at.stream_bytes},
                         {"raw_bytes", at.raw_bytes},
                         {"dropped", at.dropped},
                         {"mean_degrees", at.mean_degrees},
                         {"max_degrees", at.max_degrees}});
    return a;
}

json primitives_json(const gltf::FileReport& r) {
    json a = json::array();
    for (const gltf::PrimitiveReport& p : r.primitives)
        a.push_back(
            json{{"primitive", p.where},
                 {"vertices", p.vertices},
                 {"targets", p.targets},
                 {"structure", p.structure},
                 {"step", p.step},
                 {"bytes", p.stream_bytes},
                 {"raw_bytes", p.raw_bytes},
                 {"ratio", p.stream_bytes ? double(p.raw_bytes) / double(p.stream_bytes) : 0.0},
                 {"rms", p.rms},
                 {"max_error", p.max_error},
                 {"draco_base", p.draco_base},
                 {"draco_skipped", p.draco_skipped},
                 {"stream_base", p.stream_base},
                 {"attributes", attributes_json(p)}});
    return a;
}

std::string steps_text(const gltf::FileReport& r) {
    double lo = INFINITY, hi = 0;
    for (const auto& p : r.primitives)
        lo = std::min(lo, p.step), hi = std::max(hi, p.step);
    char buf[64];
    if (r.primitives.empty()) return "-";
    if (lo == hi)
        std::snprintf(buf, sizeof buf, "%.4g", lo);
    else
        std::snprintf(buf, sizeof buf, "%.4g..%.4g", lo, hi);
    return buf;
}

void print_summary(const std::string& out, const gltf::FileReport& r, const char* what) {
    size_t raw = 0, streams = 0;
    for (const auto& p : r.primitives)
        raw += p.raw_bytes, streams += p.stream_bytes;
    std::printf(
        "%s: %s %zu primitive%s, %zu -> %zu bytes (%.2f:1); targets %zu -> %zu bytes "
        "(%.1f:1), step %s, RMS %.4g, max %.4g\n",
        out.c_str(), what, r.primitives.size(), r.primitives.size() == 1 ? "" : "s", r.in_bytes,
        r.out_bytes, r.out_bytes ? double(r.in_bytes) / double(r.out_bytes) : 0.0, raw, streams,
        streams ? double(raw) / double(streams) : 0.0, steps_text(r).c_str(), r.rms, r.max_error);
    for (const auto& p : r.primitives)
        if (!p.draco_skipped.empty())
            std::printf("  %s: plain base, Draco cannot code it (%s)\n", p.where.c_str(),
                        p.draco_skipped.c_str());
    for (const auto& p : r.primitives)
        for (const auto& at : p.attributes) {
            if (at.dropped)
                std::printf("  %s %s targets: dropped (%zu bytes)\n", p.where.c_str(),
                            at.name.c_str(), at.raw_bytes);
            else if (at.raw_bytes && at.mean_degrees + at.max_degrees > 0)
                std::printf("  %s %s targets: %zu -> %zu bytes, angle mean %.3g, max %.3g "
                            "degrees\n",
                            p.where.c_str(), at.name.c_str(), at.raw_bytes, at.stream_bytes,
                            at.mean_degrees, at.max_degrees);
            else
                std::printf("  %s %s targets: %zu-byte stream\n", p.where.c_str(), at.name.c_str(),
                            at.stream_bytes);
        }
}

json report_json(const std::string& in, const std::string& out, const gltf::FileReport& r) {
    size_t raw = 0, streams = 0;
    for (const auto& p : r.primitives)
        raw += p.raw_bytes, streams += p.stream_bytes;
    return json{{"input", in},
                {"output", out},
                {"in_bytes", r.in_bytes},
                {"out_bytes", r.out_bytes},
                {"ratio", r.out_bytes ? double(r.in_bytes) / double(r.out_bytes) : 0.0},
                {"target_raw_bytes", raw},
                {"target_stream_bytes", streams},
                {"rms", r.rms},
                {"max_error", r.max_error},
                {"seconds", r.seconds},
                {"primitives", primitives_json(r)}};
}

} // namespace

int cmd_encode_gltf(int argc, char** argv) {
    CommandSpec spec{"encode",
                     "IN.glb|IN.gltf OUT.glb|OUT.gltf [options]",
                     "Compresses the POSITION morph targets of every triangle primitive into "
                     "EXT_hdmc_morph_compression streams; everything else passes through. Inputs "
                     "may use external or data-URI buffers, KHR_draco_mesh_compression and "
                     "KHR_mesh_quantization. A .gltf output embeds its buffer as a data URI. "
                     "--rms, --bitrate or --size choose one step for every primitive by bisection "
                     "on log(step), within 0.5 %, assuming error and size are monotone in it.",
                     gltf_encode_options(),
                     2,
                     2};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    check_gltf_output(args.positional[1]);
    gltf::EncodeOptions o = gltf_options_from(args);
    RateTarget target = rate_target_from(args);
    const std::string& in = args.positional[0];
    const bool glb = is_glb(args.positional[1]);
    gltf::Output out;
    RateResult rate;
    if (target || args.has("step")) {
        // The search's range and first guess, and the check of --step, come from the frames
        // that will be compressed.
        gltf::MorphDocument doc;
        try {
            doc = gltf::load_morph_document(in, false, o.limits);
        } catch (const gltf::Error& e) {
            throw Error(e.what());
        }
        Sequence frames;
        for (const gltf::MorphPrimitive& p : doc.primitives) {
            if (p.compressed) continue;
            frames.vertex_count += p.vertex_count;
            frames.positions.insert(frames.positions.end(), p.base.begin(), p.base.end());
            for (size_t i = 0; i < p.targets.size(); ++i)
                frames.positions.push_back(p.base[i % p.base.size()] + p.targets[i]);
        }
        doc = gltf::MorphDocument();
        const double max_abs = max_abs_coordinate(frames.positions);
        if (!target) {
            if (frames.vertex_count) check_step(o.step, max_abs, frames.vertex_count, in);
        } else {
            double diagonal = bounding_box_diagonal(frames);
            out = encode_to_target(
                target, o, diagonal > 0 ? diagonal / 1000 : 1e-3, max_abs, frames.vertex_count,
                [&](const gltf::EncodeOptions& t) { return gltf::encode_file(in, glb, t); }, rate);
        }
    }
    if (!target) {
        LazyProgress progress{args.json, nullptr};
        o.codec.progress = &LazyProgress::callback;
        o.codec.progress_user = &progress;
        try {
            out = gltf::encode_file(in, glb, o);
        } catch (const gltf::Error& e) {
            progress.finish();
            throw Error(e.what());
        }
        progress.finish();
    }
    write_file_atomic(args.positional[1], out.bytes.data(), out.bytes.size());
    if (args.json) {
        json j = report_json(in, args.positional[1], out.report);
        if (target) j["rate_control"] = rate_json(target, rate);
        std::printf("%s\n", j.dump(2).c_str());
    } else {
        print_summary(args.positional[1], out.report, "compressed");
        if (target) print_rate_summary(target, rate);
    }
    return 0;
}

int cmd_decode_gltf(int argc, char** argv) {
    CommandSpec spec{"decode",
                     "IN.glb|IN.gltf OUT.glb|OUT.gltf",
                     "Writes a plain glTF: every EXT_hdmc_morph_compression primitive gets its "
                     "morph targets back as ordinary accessors, and the extension is removed.",
                     {kMaxMemoryOption, kOutsideFolderOption},
                     2,
                     2};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    check_gltf_output(args.positional[1]);
    gltf::Output out;
    try {
        out = gltf::decode_file(args.positional[0], is_glb(args.positional[1]), limits_from(args));
    } catch (const gltf::Error& e) {
        throw Error(e.what());
    }
    write_file_atomic(args.positional[1], out.bytes.data(), out.bytes.size());
    if (args.json)
        std::printf(
            "%s\n",
            report_json(args.positional[0], args.positional[1], out.report).dump(2).c_str());
    else
        std::printf("%s: decoded %zu primitive%s, %zu -> %zu bytes\n", args.positional[1].c_str(),
                    out.report.primitives.size(), out.report.primitives.size() == 1 ? "" : "s",
                    out.report.in_bytes, out.report.out_bytes);
    return 0;
}

int cmd_info_gltf(int argc, char** argv) {
    CommandSpec spec{"info",
                     "FILE.glb|FILE.gltf [--json]",
                     "Lists the primitives with morph targets: vertices, targets, and for "
                     "EXT_hdmc_morph_compression ones the structure, step, stream bytes and ratio "
                     "against float32 targets (for plain ones, the bytes of their target data), "
                     "and each NORMAL / TANGENT stream's step (in unit-normal units) and bytes. "
                     "Errors need the original: RMS and angular error (degrees): see hdmc eval.",
                     {kMaxMemoryOption, kOutsideFolderOption},
                     1,
                     1};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    gltf::FileReport r;
    try {
        r = gltf::describe_file(args.positional[0], limits_from(args));
    } catch (const gltf::Error& e) {
        throw Error(e.what());
    }
    if (args.json) {
        json j{{"file", args.positional[0]},
               {"bytes", r.in_bytes},
               {"primitives", primitives_json(r)}};
        for (json& p : j["primitives"]) {
            p.erase("rms"), p.erase("max_error"); // unknown without the original (hdmc eval)
            for (json& at : p["attributes"])
                at.erase("mean_degrees"), at.erase("max_degrees");
        }
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("%s: %zu bytes, %zu primitive%s with morph targets\n", args.positional[0].c_str(),
                r.in_bytes, r.primitives.size(), r.primitives.size() == 1 ? "" : "s");
    std::printf("  %-28s %8s %7s %-9s %10s %10s %8s\n", "primitive", "vertices", "targets",
                "structure", "step", "bytes", "ratio");
    for (const auto& p : r.primitives) {
        std::printf("  %-28s %8zu %7zu %-9s %10.4g %10zu %8.1f\n", p.where.c_str(), p.vertices,
                    p.targets, p.structure.c_str(), p.step, p.stream_bytes,
                    p.stream_bytes ? double(p.raw_bytes) / double(p.stream_bytes) : 0.0);
        for (const auto& at : p.attributes)
            std::printf("    + %-24s %8s %7s %-9s %10.4g %10zu %8.1f\n",
                        (at.name + " targets").c_str(), "", "", "", at.step, at.stream_bytes,
                        at.stream_bytes ? double(at.raw_bytes) / double(at.stream_bytes) : 0.0);
    }
    return 0;
}

int cmd_convert(int argc, char** argv) {
    std::vector<OptionSpec> options = gltf_encode_options();
    options.insert(options.begin(),
                   {"fps", "N", "frames per second of the animation (default 30)"});
    options.push_back({"no-compress", nullptr, "write plain float morph targets"});
    options.push_back({"with-normals", nullptr,
                       "also write each frame's area-weighted vertex normals (NORMAL attribute "
                       "and NORMAL targets), as a smooth-shaded export carries them"});
    CommandSpec spec{
        "convert",
        "FRAMES_DIR OUT.glb|OUT.gltf [--fps 30] [--step S | --rms R | --bitrate B | --size "
        "BYTES] [--no-compress]",
        "Turns an OBJ sequence (natural sort order, constant faces) into a mesh-cache "
        "glTF: base = frame 0, one morph target per later frame, one `weights` "
        "animation with one LINEAR key per frame and one-hot weights. The targets are "
        "compressed with EXT_hdmc_morph_compression unless --no-compress.",
        options,
        2,
        2};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    check_gltf_output(args.positional[1]);
    double fps = args.number("fps", 30);
    if (!(fps > 0)) throw Error("--fps must be > 0", 2);
    gltf::EncodeOptions o = gltf_options_from(args);
    RateTarget target = rate_target_from(args);
    if (target && args.flags.count("no-compress"))
        throw Error(
            std::string("--") + target.option() + " and --no-compress are mutually exclusive", 2);
    const std::string& dir = args.positional[0];
    const bool compress = !args.flags.count("no-compress");
    Sequence s = read_obj_sequence(dir, args.json, o.limits.max_memory);
    if (s.frame_count < 2) throw Error(dir + ": a mesh cache needs at least 2 frames");
    // A glTF triangle primitive needs at least one triangle, whatever the coding mode.
    if (s.indices.empty())
        throw Error(dir + ": no faces ('f' lines): a mesh-cache glTF needs triangles");
    if (compress) check_encodable(s, o.codec, args.has("step"), dir);
    std::vector<std::string> names;
    for (const std::string& f : s.files) {
        std::string n = f.substr(f.find_last_of('/') + 1);
        names.push_back(n.substr(0, n.find_last_of('.')));
    }
    // The mesh cache is built in memory, so the library's messages name its internal mesh;
    // the user knows the folder.
    auto build = [&](const gltf::EncodeOptions* options) {
        try {
            return gltf::build_mesh_cache(s.positions.data(), s.vertex_count, s.frame_count,
                                          s.indices.data(), s.indices.size() / 3, fps, names,
                                          is_glb(args.positional[1]), options,
                                          args.flags.count("with-normals") > 0);
        } catch (const gltf::Error& e) {
            std::string what = e.what();
            for (const char* internal : {"(mesh cache): ", "meshes[0].primitives[0]: "})
                if (what.compare(0, std::strlen(internal), internal) == 0)
                    what.erase(0, std::strlen(internal));
            throw Error(dir + ": " + what);
        }
    };
    gltf::Output out;
    RateResult rate;
    if (target) {
        double diagonal = bounding_box_diagonal(s);
        out = encode_to_target(
            target, o, diagonal > 0 ? diagonal / 1000 : 1e-3, max_abs_coordinate(s.positions),
            s.vertex_count, [&](const gltf::EncodeOptions& t) { return build(&t); }, rate);
    } else {
        LazyProgress progress{args.json, nullptr};
        o.codec.progress = &LazyProgress::callback;
        o.codec.progress_user = &progress;
        try {
            out = build(compress ? &o : nullptr);
        } catch (const Error&) {
            progress.finish();
            throw;
        }
        progress.finish();
    }
    write_file_atomic(args.positional[1], out.bytes.data(), out.bytes.size());
    if (args.json) {
        json j = report_json(args.positional[0], args.positional[1], out.report);
        j["frames"] = s.frame_count;
        j["vertices"] = s.vertex_count;
        j["triangles"] = s.indices.size() / 3;
        j["fps"] = fps;
        if (target) j["rate_control"] = rate_json(target, rate);
        std::printf("%s\n", j.dump(2).c_str());
    } else if (args.flags.count("no-compress")) {
        std::printf("%s: mesh cache (plain), %zu frames x %zu vertices, %zu -> %zu bytes\n",
                    args.positional[1].c_str(), s.frame_count, s.vertex_count, out.report.in_bytes,
                    out.report.out_bytes);
    } else {
        print_summary(args.positional[1], out.report, "mesh cache,");
        if (target) print_rate_summary(target, rate);
    }
    return 0;
}

namespace {

// A small SVG rate-distortion plot: bytes (log) against RMS (log), one polyline per codec.
std::string rd_svg(const std::vector<gltf::IFrameResult>& rs, const std::string& title) {
    double bmin = INFINITY, bmax = 0, emin = INFINITY, emax = 0;
    for (const auto& r : rs)
        if (r.rms > 0) {
            bmin = std::min(bmin, double(r.bytes)), bmax = std::max(bmax, double(r.bytes));
            emin = std::min(emin, r.rms), emax = std::max(emax, r.rms);
        }
    if (!(bmax > bmin)) bmax = bmin * 2;
    if (!(emax > emin)) emax = emin * 2;
    const double W = 640, H = 420, L = 70, R = 170, T = 30, B = 50;
    auto x = [&](double b) {
        return L + (std::log(b) - std::log(bmin)) / (std::log(bmax) - std::log(bmin)) * (W - L - R);
    };
    auto y = [&](double e) {
        return T + (std::log(emax) - std::log(e)) / (std::log(emax) - std::log(emin)) * (H - T - B);
    };
    std::string s;
    char buf[256];
    std::snprintf(
        buf, sizeof buf,
        "<svg xmlns='http://www.w3.org/2000/svg' width='%g' height='%g' font-family='sans-serif' "
        "font-size='12'>\n<rect width='100%%' height='100%%' fill='white'/>\n",
        W, H);
    s += buf;
    std::snprintf(buf, sizeof buf,
                  "<text x='%g' y='18'>%s</text>\n<rect x='%g' y='%g' width='%g' height='%g' "
                  "fill='none' stroke='black'/>\n",
                  L, title.c_str(), L, T, W - L - R, H - T - B);
    s += buf;
    std::snprintf(buf, sizeof buf,
                  "<text x='%g' y='%g'>bytes (log) %.0f .. %.0f</text>\n<text x='5' y='%g'>RMS "
                  "(log)</text>\n<text x='5' y='%g'>%.3g</text><text x='5' y='%g'>%.3g</text>\n",
                  L, H - 15, bmin, bmax, T + 15, T + 5, emax, H - B, emin);
    s += buf;
    const char* colors[] = {"#d62728", "#1f77b4", "#2ca02c"};
    const char* names[] = {"hdmc", "draco-edgebreaker", "draco-sequential"};
    for (int c = 0; c < 3; ++c) {
        std::string pts;
        for (const auto& r : rs)
            if (r.codec == names[c] && r.rms > 0) {
                std::snprintf(buf, sizeof buf, "%.1f,%.1f ", x(double(r.bytes)), y(r.rms));
                pts += buf;
            }
        std::snprintf(buf, sizeof buf,
                      "<polyline fill='none' stroke='%s' stroke-width='2' points='%s'/>\n<text "
                      "x='%g' y='%g' fill='%s'>%s</text>\n",
                      colors[c], pts.c_str(), W - R + 10, T + 20 + 18 * c, colors[c], names[c]);
        s += buf;
    }
    return s + "</svg>\n";
}

} // namespace

int cmd_compare_iframe(int argc, char** argv) {
    CommandSpec spec{
        "compare-iframe",
        "IN.glb|IN.gltf|FRAMES_DIR [--min-bits 8] [--max-bits 16] [--svg FILE]",
        "Codes the I frame (the base mesh: the first primitive with morph targets, or "
        "frame 0 of an OBJ sequence) with HDMC intra coding at steps diagonal/125 .. "
        "diagonal/16000 and with Draco (Edgebreaker and sequential, position "
        "quantisation min..max bits, speed 3 = draco_encoder -cl 7). Bytes include the "
        "connectivity; RMS is the Euclidean vertex error.",
        {{"min-bits", "N", "lowest Draco quantisation (default 8)"},
         {"max-bits", "N", "highest Draco quantisation (default 16)"},
         {"svg", "FILE", "also write a rate-distortion plot"},
         kMaxMemoryOption},
        1,
        1};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    int lo = int(args.count("min-bits", 8, 1, 30)), hi = int(args.count("max-bits", 16, 1, 30));
    if (lo > hi) throw Error("--min-bits must not exceed --max-bits", 2);
    const std::string& in = args.positional[0];
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    if (is_directory(in)) {
        Sequence s = read_obj_sequence(in, true, max_memory_from(args));
        pos.assign(s.positions.begin(), s.positions.begin() + long(s.vertex_count * 3));
        idx = s.indices;
    } else {
        try {
            gltf::load_base_mesh(in, pos, idx);
        } catch (const gltf::Error& e) {
            throw Error(e.what());
        }
    }
    Sequence first;
    first.vertex_count = pos.size() / 3;
    first.frame_count = 1;
    first.positions = pos;
    double diag = bounding_box_diagonal(first);
    std::vector<double> steps;
    for (double div : {125, 250, 500, 1000, 2000, 4000, 8000, 16000})
        steps.push_back(diag > 0 ? diag / div : 1e-3);
    std::vector<gltf::IFrameResult> rs;
    try {
        rs = gltf::compare_iframe(pos.data(), pos.size() / 3, idx.data(), idx.size() / 3, steps, lo,
                                  hi, max_memory_from(args));
    } catch (const gltf::Error& e) {
        throw Error(in + ": " + e.what());
    }
    if (args.has("svg")) {
        std::string svg = rd_svg(rs, in + ": I frame, bytes vs RMS");
        write_file_atomic(args.get("svg", ""), svg.data(), svg.size());
    }
    if (args.json) {
        json a = json::array();
        for (const auto& r : rs)
            a.push_back(json{{"codec", r.codec},
                             {"bits", r.bits},
                             {"step", r.step},
                             {"bytes", r.bytes},
                             {"bpv", 8.0 * double(r.bytes) / double(pos.size() / 3)},
                             {"rms", r.rms},
                             {"rms_over_diagonal", diag > 0 ? r.rms / diag : 0}});
        std::printf("%s\n", json{{"input", in},
                                 {"vertices", pos.size() / 3},
                                 {"triangles", idx.size() / 3},
                                 {"bbox_diagonal", diag},
                                 {"results", a}}
                                .dump(2)
                                .c_str());
        return 0;
    }
    std::printf("%s: I frame of %zu vertices, %zu triangles, bbox diagonal %.4g\n", in.c_str(),
                pos.size() / 3, idx.size() / 3, diag);
    std::printf("| codec | setting | bytes | bits/vertex | RMS | RMS / diagonal "
                "|\n|---|---|---:|---:|---:|---:|\n");
    for (const auto& r : rs) {
        char setting[48];
        if (r.codec == "hdmc")
            std::snprintf(setting, sizeof setting, "step diag/%.0f", diag / r.step);
        else
            std::snprintf(setting, sizeof setting, "%d bits", r.bits);
        std::printf("| %s | %s | %zu | %.2f | %.4g | %.2e |\n", r.codec.c_str(), setting, r.bytes,
                    8.0 * double(r.bytes) / double(pos.size() / 3), r.rms,
                    diag > 0 ? r.rms / diag : 0);
    }
    return 0;
}

} // namespace hdmc::cli
