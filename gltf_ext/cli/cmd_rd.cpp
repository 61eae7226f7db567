// Experiments: rate-distortion sweeps with a Bjontegaard table and plot (rd), and
// throughput/memory benchmarks (bench).

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "cli.h"
#include "commands.h"

namespace hdmc::cli {

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, sep))
        if (!item.empty()) out.push_back(item);
    return out;
}

// A curve is a structure name with optional '+' modifiers, e.g. "ibp+b3+distance" or
// "ipp+values": b<N>, ltr<N>, first (predictor), values/indices (k source), distance (bipred),
// separate (remainder model), best/paper (coding mode). They override the command's own options for
// that curve.
void apply_variant(Args& a, const std::string& variant) {
    std::vector<std::string> parts = split(variant, '+');
    if (parts.empty()) throw Error("empty structure name", 2);
    a.values["structure"] = parts[0];
    for (size_t i = 1; i < parts.size(); ++i) {
        const std::string& m = parts[i];
        if (m.size() > 1 && m[0] == 'b' && std::isdigit((unsigned char)m[1]))
            a.values["b"] = m.substr(1);
        else if (m.size() > 3 && m.compare(0, 3, "ltr") == 0)
            a.values["ltr-period"] = m.substr(3);
        else if (m == "first")
            a.values["predictor"] = "first";
        else if (m == "values")
            a.values["k-source"] = "values";
        else if (m == "indices")
            a.values["k-source"] = "indices";
        else if (m == "distance")
            a.values["bipred"] = "distance";
        else if (m == "separate")
            a.flags["separate-remainder"] = true;
        else if (m == "best")
            a.values["mode"] = "best";
        else if (m == "paper")
            a.values["mode"] = "paper";
        else
            throw Error("unknown modifier '" + m + "' in '" + variant + "'", 2);
    }
}

struct RdPoint {
    std::string structure;
    double step = 0;
    size_t bytes = 0;
    hdmc_error_metrics m{};
};

struct Series {
    std::string name;
    std::vector<double> x, y; // file size in bytes, RMS
};

// An RMS-vs-file-size plot like the paper's Fig. 4, as a self-contained SVG.
std::string rd_svg(const std::string& title, const std::vector<Series>& series) {
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (const Series& s : series)
        for (size_t i = 0; i < s.x.size(); ++i) {
            x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
            y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
        }
    if (!(x1 > x0)) x1 = x0 + 1;
    if (!(y1 > y0)) y1 = y0 + 1e-9;
    const double W = 640, H = 420, L = 80, R = 150, T = 40, B = 50;
    auto px = [&](double x) { return L + (x - x0) / (x1 - x0) * (W - L - R); };
    auto py = [&](double y) { return H - B - (y - y0) / (y1 - y0) * (H - T - B); };
    const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
    std::ostringstream o;
    char buf[256];
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
         "fill=\"white\"/>\n";
    o << "<text x=\"" << W / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << title
      << "</text>\n";
    std::snprintf(buf, sizeof buf,
                  "<rect x=\"%g\" y=\"%g\" width=\"%g\" height=\"%g\" fill=\"none\" "
                  "stroke=\"black\"/>\n",
                  L, T, W - L - R, H - T - B);
    o << buf;
    for (int i = 0; i <= 4; ++i) {
        double xv = x0 + (x1 - x0) * i / 4, yv = y0 + (y1 - y0) * i / 4;
        std::snprintf(buf, sizeof buf,
                      "<text x=\"%g\" y=\"%g\" text-anchor=\"middle\">%.0f</text>\n"
                      "<text x=\"%g\" y=\"%g\" text-anchor=\"end\">%.3g</text>\n",
                      px(xv), H - B + 16, xv / 1024, L - 6, py(yv) + 4, yv);
        o << buf;
    }
    o << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 12
      << "\" text-anchor=\"middle\">file size (KiB)</text>\n";
    o << "<text transform=\"translate(18," << (T + H - B) / 2
      << ") rotate(-90)\" text-anchor=\"middle\">RMS</text>\n";
    for (size_t s = 0; s < series.size(); ++s) {
        const char* c = colours[s % 6];
        std::vector<size_t> order(series[s].x.size());
        for (size_t i = 0; i < order.size(); ++i)
            order[i] = i;
        std::sort(order.begin(), order.end(),
                  [&](size_t a, size_t b) { return series[s].x[a] < series[s].x[b]; });
        o << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"2\" points=\"";
        for (size_t i : order)
            o << px(series[s].x[i]) << "," << py(series[s].y[i]) << " ";
        o << "\"/>\n";
        for (size_t i : order) {
            std::snprintf(buf, sizeof buf, "<circle cx=\"%g\" cy=\"%g\" r=\"3\" fill=\"%s\"/>\n",
                          px(series[s].x[i]), py(series[s].y[i]), c);
            o << buf;
        }
        std::snprintf(buf, sizeof buf,
                      "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"%s\" "
                      "stroke-width=\"2\"/><text x=\"%g\" y=\"%g\">%s</text>\n",
                      W - R + 12, T + 14 + 18.0 * s, W - R + 32, T + 14 + 18.0 * s, c, W - R + 38,
                      T + 18 + 18.0 * s, series[s].name.c_str());
        o << buf;
    }
    o << "</svg>\n";
    return o.str();
}

} // namespace

int cmd_rd(int argc, char** argv) {
    std::vector<OptionSpec> options = {
        {"steps", "A,B,...", "quantizer steps (required)"},
        {"structures", "S,...",
         "curves (default ipp,ibp,hmocc); modifiers: ibp+b3, ltr+ltr16, "
         "ipp+first, ipp+indices, ibp+distance, ipp+separate, ipp+best"},
        {"anchor", "S", "structure the BD table is relative to (default hmocc, else the first)"},
        {"out", "DIR", "write rd.csv, bd.md and rd.svg into DIR"},
        {"title", "TEXT", "plot title (default: the folder name)"},
        {"threads", "N", "parallel encodes (default 2)"},
        kMaxMemoryOption,
    };
    for (const OptionSpec& o : kEncodeOptions)
        if (std::string(o.name) != "step" && std::string(o.name) != "structure")
            options.push_back(o);
    CommandSpec spec{
        "rd",
        "FRAMES_DIR --steps A,B,... [--structures ipp,ibp,hmocc] [--out DIR]",
        "Encodes FRAMES_DIR with every structure at every step and reports file size, "
        "RMS and KG per point (CSV), a Bjontegaard table (BD file size %% at equal RMS, "
        "and BD RMS, piecewise cubic) relative to the anchor structure, and an "
        "RMS-vs-file-size plot (SVG).",
        options,
        1,
        1};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    if (!args.has("steps")) throw Error("--steps is required", 2);
    std::vector<double> steps;
    for (const std::string& s : split(args.get("steps", ""), ',')) {
        char* end = nullptr;
        double v = std::strtod(s.c_str(), &end);
        if (*end || !(v > 0)) throw Error("--steps: bad step '" + s + "'", 2);
        steps.push_back(v);
    }
    std::vector<std::string> structures = split(args.get("structures", "ipp,ibp,hmocc"), ',');
    for (const std::string& s : structures) {
        Args probe = args;
        apply_variant(probe, s);
        encode_options_from(probe, 1.0);
    }
    std::string anchor = args.get(
        "anchor", std::find(structures.begin(), structures.end(), "hmocc") != structures.end()
                      ? "hmocc"
                      : structures[0]);
    if (std::find(structures.begin(), structures.end(), anchor) == structures.end())
        throw Error("--anchor " + anchor + " is not among --structures", 2);
    unsigned threads = args.count("threads", 2, 1, 64);

    Sequence seq = read_obj_sequence(args.positional[0], args.json, max_memory_from(args));
    for (const std::string& st : structures) {
        Args a = args;
        apply_variant(a, st);
        check_encodable(seq, encode_options_from(a, 1.0), false, args.positional[0]);
    }
    for (double st : steps)
        check_step(st, max_abs_coordinate(seq.positions), seq.vertex_count, args.positional[0]);
    std::vector<RdPoint> points;
    for (const std::string& s : structures)
        for (double st : steps)
            points.push_back(RdPoint{s, st, 0, {}});

    Progress progress("rd", points.size(), args.json);
    std::atomic<size_t> next{0}, done{0};
    std::mutex error_mutex;
    std::string error;
    auto worker = [&]() {
        std::vector<uint8_t> stream(
            hdmc_encode_bound(seq.vertex_count, seq.frame_count, seq.indices.size() / 3));
        std::vector<float> recon(seq.positions.size());
        for (size_t i; (i = next++) < points.size();) {
            RdPoint& p = points[i];
            Args a = args;
            apply_variant(a, p.structure);
            hdmc_encode_options o;
            try {
                o = encode_options_from(a, p.step);
            } catch (const Error& e) {
                std::lock_guard<std::mutex> lock(error_mutex);
                error = e.what();
                return;
            }
            o.step = p.step;
            hdmc_result r =
                hdmc_encode(stream.data(), stream.size(), &p.bytes, seq.positions.data(),
                            seq.vertex_count, seq.frame_count, seq.indices.data(),
                            seq.indices.size() / 3, &o, recon.data(), nullptr);
            if (r != HDMC_OK) {
                std::lock_guard<std::mutex> lock(error_mutex);
                error = args.positional[0] + ": " + hdmc_result_message(r);
                return;
            }
            hdmc_measure_error(&p.m, seq.positions.data(), recon.data(), seq.vertex_count,
                               seq.frame_count);
            std::lock_guard<std::mutex> lock(error_mutex);
            progress.update(++done);
        }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t)
        pool.emplace_back(worker);
    for (std::thread& t : pool)
        t.join();
    progress.finish();
    if (!error.empty()) throw Error(error);

    std::ostringstream csv;
    csv << "structure,step,bytes,bpvf,rms,rms_coordinate,max_error,kg,psnr\n";
    json jpoints = json::array();
    for (const RdPoint& p : points) {
        double bpvf = hdmc_bits_per_vertex_frame(p.bytes, seq.vertex_count, seq.frame_count);
        char line[256];
        std::snprintf(line, sizeof line, "%s,%.8g,%zu,%.6g,%.8g,%.8g,%.8g,%.8g,%.6g\n",
                      p.structure.c_str(), p.step, p.bytes, bpvf, p.m.rms, p.m.rms_coordinate,
                      p.m.max_error, p.m.kg, p.m.psnr);
        csv << line;
        jpoints.push_back(json{{"structure", p.structure},
                               {"step", p.step},
                               {"bytes", p.bytes},
                               {"bpvf", bpvf},
                               {"rms", p.m.rms},
                               {"kg", p.m.kg},
                               {"psnr", p.m.psnr}});
    }

    std::vector<Series> series;
    for (const std::string& s : structures) {
        Series se{s, {}, {}};
        for (const RdPoint& p : points)
            if (p.structure == s) se.x.push_back(double(p.bytes)), se.y.push_back(p.m.rms);
        series.push_back(se);
    }
    const Series& base = *std::find_if(series.begin(), series.end(),
                                       [&](const Series& s) { return s.name == anchor; });
    std::ostringstream md;
    md << "| structure | BD RMS | BD file size (%) |\n|---|---|---|\n";
    json jbd = json::object();
    for (const Series& s : series) {
        if (s.name == anchor) continue;
        double rate = NAN, rms = NAN;
        hdmc_result r1 = hdmc_bd_rate(&rate, base.x.data(), base.y.data(), base.x.size(),
                                      s.x.data(), s.y.data(), s.x.size(), HDMC_BD_PCHIP);
        hdmc_result r2 = hdmc_bd_quality(&rms, base.x.data(), base.y.data(), base.x.size(),
                                         s.x.data(), s.y.data(), s.x.size(), HDMC_BD_PCHIP);
        char line[160], a[32] = "n/a", b[32] = "n/a";
        if (r2 == HDMC_OK) std::snprintf(a, sizeof a, "%.4g", rms);
        if (r1 == HDMC_OK) std::snprintf(b, sizeof b, "%.2f", rate);
        std::snprintf(line, sizeof line, "| %s | %s | %s |\n", s.name.c_str(), a, b);
        md << line;
        jbd[s.name] = json{{"bd_rms", r2 == HDMC_OK ? json(rms) : json(nullptr)},
                           {"bd_rate_percent", r1 == HDMC_OK ? json(rate) : json(nullptr)}};
    }

    std::string title = args.get("title", "");
    if (title.empty()) {
        std::string dir = args.positional[0];
        while (dir.size() > 1 && dir.back() == '/')
            dir.pop_back();
        title = dir.substr(dir.find_last_of('/') + 1);
    }
    if (args.has("out")) {
        std::string out = args.get("out", "");
        OutputFiles files;
        files.make_folder(out);
        std::string c = csv.str(), m = md.str(), svg = rd_svg(title, series);
        files.add(out + "/rd.csv", c.data(), c.size());
        files.add(out + "/bd.md", m.data(), m.size());
        files.add(out + "/rd.svg", svg.data(), svg.size());
        files.commit();
    }
    if (args.json) {
        std::printf("%s\n", json{{"sequence", title},
                                 {"frames", seq.frame_count},
                                 {"vertices", seq.vertex_count},
                                 {"anchor", anchor},
                                 {"points", jpoints},
                                 {"bd", jbd}}
                                .dump(2)
                                .c_str());
    } else {
        std::printf("%s%s\nBD relative to %s (equal RMS, piecewise cubic):\n%s", title.c_str(),
                    ("\n" + csv.str()).c_str(), anchor.c_str(), md.str().c_str());
    }
    return 0;
}

// ------------------------------------------------------------------------------------------------

namespace {

// VmHWM belongs to this address space; getrusage's maxrss would carry the forking parent's peak
// across exec.
long peak_rss_kib() {
    FILE* f = std::fopen("/proc/self/status", "r");
    if (!f) return -1;
    char line[256];
    long kib = -1;
    while (std::fgets(line, sizeof line, f))
        if (std::sscanf(line, "VmHWM: %ld kB", &kib) == 1) break;
    std::fclose(f);
    return kib;
}

// Runs this executable again on a stream file to measure the decoder's peak memory in a
// process that holds nothing else (decode=false measures the baseline: the file alone).
long child_peak_rss(const std::string& stream_path, bool decode) {
    int fds[2];
    if (pipe(fds) != 0) return -1;
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fds[1], 1);
        close(fds[0]);
        execl("/proc/self/exe", "hdmc", "bench", "--memory-probe", decode ? "decode" : "load",
              stream_path.c_str(), (char*)nullptr);
        _exit(127);
    }
    close(fds[1]);
    char buf[64] = {0};
    ssize_t n = read(fds[0], buf, sizeof buf - 1);
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    return n > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0 ? std::atol(buf) : -1;
}

int memory_probe(const std::string& what, const std::string& path) {
    std::vector<uint8_t> stream = read_file(path);
    if (what == "decode") {
        hdmc_decoder* d = nullptr;
        if (hdmc_decoder_create(&d, stream.data(), stream.size()) != HDMC_OK) return 1;
        std::vector<float> frame(size_t(hdmc_decoder_info(d)->vertex_count) * 3);
        for (uint32_t f = 0; f < hdmc_decoder_info(d)->frame_count; ++f)
            if (hdmc_decoder_decode_frame(d, f, frame.data(), frame.size()) != HDMC_OK) return 1;
        hdmc_decoder_destroy(d);
    }
    std::printf("%ld\n", peak_rss_kib());
    return 0;
}

} // namespace

int cmd_bench(int argc, char** argv) {
    if (argc == 3 && std::string(argv[0]) == "--memory-probe")
        return memory_probe(argv[1], argv[2]);
    std::vector<OptionSpec> options = kEncodeOptions;
    options.push_back({"repeat", "N", "runs of each measurement; the fastest counts (default 3)"});
    options.push_back(kMaxMemoryOption);
    CommandSpec spec{"bench",
                     "FRAMES_DIR [--step S] [--structure S] [--repeat N]",
                     "Measures on one core: encode and decode throughput in vertex-frames per "
                     "second, the range coder's binary-symbol rate, per-frame streaming decode "
                     "time, and the streaming decoder's peak memory (in a separate process, less "
                     "the memory of the stream itself).",
                     options,
                     1,
                     1};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    unsigned repeat = args.count("repeat", 3, 1, 100);
    Sequence s = read_obj_sequence(args.positional[0], true, max_memory_from(args));
    hdmc_encode_options o = encode_options_from(args, bounding_box_diagonal(s) / 1000);
    check_encodable(s, o, args.has("step"), args.positional[0]);
    double vf = double(s.vertex_count) * double(s.frame_count);

    std::vector<uint8_t> stream(
        hdmc_encode_bound(s.vertex_count, s.frame_count, s.indices.size() / 3));
    std::vector<hdmc_frame_info> frames(s.frame_count);
    size_t written = 0;
    double encode_best = INFINITY;
    for (unsigned i = 0; i < repeat; ++i) {
        double t0 = now_seconds();
        hdmc_result r = hdmc_encode(stream.data(), stream.size(), &written, s.positions.data(),
                                    s.vertex_count, s.frame_count, s.indices.data(),
                                    s.indices.size() / 3, &o, nullptr, frames.data());
        encode_best = std::min(encode_best, now_seconds() - t0);
        if (r != HDMC_OK) throw Error(args.positional[0] + ": " + hdmc_result_message(r));
    }
    stream.resize(written);
    uint64_t symbols = 0;
    for (const hdmc_frame_info& f : frames)
        symbols += f.symbol_count;

    std::vector<float> out(s.positions.size());
    double decode_best = INFINITY;
    for (unsigned i = 0; i < repeat; ++i) {
        double t0 = now_seconds();
        hdmc_result r = hdmc_decode(out.data(), out.size(), stream.data(), stream.size());
        decode_best = std::min(decode_best, now_seconds() - t0);
        if (r != HDMC_OK) throw Error(args.positional[0] + ": " + hdmc_result_message(r));
    }

    // Display-order playback through the streaming decoder, as the viewer does it.
    hdmc_decoder* d = nullptr;
    hdmc_decoder_create(&d, stream.data(), stream.size());
    std::vector<float> frame(s.vertex_count * 3);
    double worst = 0, total = 0;
    for (uint32_t f = 0; f < s.frame_count; ++f) {
        double t0 = now_seconds();
        hdmc_decoder_decode_frame(d, f, frame.data(), frame.size());
        double t = now_seconds() - t0;
        worst = std::max(worst, t);
        total += t;
    }
    hdmc_decoder_destroy(d);

    char tmpl[] = "/tmp/hdmc-bench-XXXXXX";
    int fd = mkstemp(tmpl);
    long decode_kib = -1, load_kib = -1;
    if (fd >= 0) {
        close(fd);
        write_file_atomic(tmpl, stream.data(), stream.size());
        decode_kib = child_peak_rss(tmpl, true);
        load_kib = child_peak_rss(tmpl, false);
        std::remove(tmpl);
    }
    long decoder_kib = decode_kib >= 0 && load_kib >= 0 ? decode_kib - load_kib : -1;

    json j{{"frames", s.frame_count},
           {"vertices", s.vertex_count},
           {"structure", hdmc_structure_name(o.structure)},
           {"step", o.step},
           {"bytes", written},
           {"symbols_per_vertex_frame", double(symbols) / vf},
           {"encode_seconds", encode_best},
           {"encode_vertex_frames_per_second", vf / encode_best},
           {"decode_seconds", decode_best},
           {"decode_vertex_frames_per_second", vf / decode_best},
           {"decode_symbols_per_second", double(symbols) / decode_best},
           {"stream_decode_ms_per_frame", 1000 * total / double(s.frame_count)},
           {"stream_decode_ms_worst_frame", 1000 * worst},
           {"decoder_peak_kib", decoder_kib},
           {"all_frames_kib", double(s.positions.size() * 4) / 1024}};
    if (args.json) {
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("%zu frames x %zu vertices, %s, step %.6g: %zu bytes, %.2f binary symbols per "
                "vertex-frame\n",
                s.frame_count, s.vertex_count, hdmc_structure_name(o.structure), o.step, written,
                double(symbols) / vf);
    std::printf("encode: %.3f s  %.2f M vertex-frames/s\n", encode_best, vf / encode_best / 1e6);
    std::printf("decode: %.3f s  %.2f M vertex-frames/s  %.1f M binary symbols/s\n", decode_best,
                vf / decode_best / 1e6, double(symbols) / decode_best / 1e6);
    std::printf("streaming decode: %.3f ms/frame mean, %.3f ms worst\n",
                1000 * total / double(s.frame_count), 1000 * worst);
    std::printf("decoder peak memory: %ld KiB (all decoded frames would take %.0f KiB)\n",
                decoder_kib, double(s.positions.size() * 4) / 1024);
    return 0;
}

} // namespace hdmc::cli
