// Paper mode, version 1 (prediction from IDCT outputs) against version 4 (prediction in the DCT
// domain) on the same input and step: stream bytes, RMS, and encode and decode time as ratios
// measured in the same run (docs/RESULTS.md, "Paper-mode determinism (version 4)").
//
//   hdmc_bench_paper [--step S] [--repeat R] [--jitter J] [--structures LIST] INPUT...
//
// INPUT: a folder of OBJ frames, or "sample" (the built-in sample, 24 x 32 rings, 120 frames).
// LIST: structures, comma-separated, NAME-first for the first-order predictor (default: all).
// Each measurement alternates the two versions R times and keeps the fastest of each. With
// --jitter, each version is also encoded at steps S (1 + j 2^-40), j = 1 ... J, and the range
// of sizes reported: where the closed loop is chaotic (first-order extrapolation), a change of
// the step in the 12th digit moves the size by percents, which is the noise any comparison of
// two encoders of that structure has.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "cli.h"
#include "hdmc.h"

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

struct Run {
    size_t bytes = 0;
    double rms = 0, encode_s = 1e300, decode_s = 1e300;
    bool identical = false;      // encoder reconstruction == decoder output
    std::vector<uint8_t> stream; // as written
};

Run measure(const hdmc::cli::Sequence& s, const hdmc_encode_options& o) {
    Run r;
    std::vector<uint8_t> stream(
        hdmc_encode_bound(s.vertex_count, s.frame_count, s.indices.size() / 3));
    std::vector<float> recon(s.positions.size()), decoded(s.positions.size());
    size_t written = 0;
    double t = now();
    if (hdmc_encode(stream.data(), stream.size(), &written, s.positions.data(), s.vertex_count,
                    s.frame_count, s.indices.data(), s.indices.size() / 3, &o, recon.data(),
                    nullptr) != HDMC_OK) {
        std::fprintf(stderr, "encode failed\n");
        std::exit(1);
    }
    r.encode_s = now() - t;
    r.bytes = written;
    t = now();
    if (hdmc_decode(decoded.data(), decoded.size(), stream.data(), written) != HDMC_OK) {
        std::fprintf(stderr, "decode failed\n");
        std::exit(1);
    }
    r.decode_s = now() - t;
    r.identical = std::memcmp(recon.data(), decoded.data(), decoded.size() * sizeof(float)) == 0;
    hdmc_error_metrics m;
    hdmc_measure_error(&m, s.positions.data(), decoded.data(), s.vertex_count, s.frame_count);
    r.rms = m.rms;
    stream.resize(written);
    r.stream.swap(stream);
    return r;
}

} // namespace

int main(int argc, char** argv) {
    double step = 0.004;
    int repeat = 3, jitter = 0;
    std::vector<std::string> structures = {"ipp",       "ipp-first",   "ibp",
                                           "ibp-first", "ltr",         "ltr-first",
                                           "hmocc",     "hmocc-first", "base"},
                             inputs;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--step" && i + 1 < argc) {
            step = std::atof(argv[++i]);
        } else if (a == "--jitter" && i + 1 < argc) {
            jitter = std::max(0, std::atoi(argv[++i]));
        } else if (a == "--repeat" && i + 1 < argc) {
            repeat = std::max(1, std::atoi(argv[++i]));
        } else if (a == "--structures" && i + 1 < argc) {
            structures.clear();
            std::string list = argv[++i];
            for (size_t p = 0; p <= list.size();) {
                size_t q = list.find(',', p);
                if (q == std::string::npos) q = list.size();
                structures.push_back(list.substr(p, q - p));
                p = q + 1;
            }
        } else if (a == "--help" || a[0] == '-') {
            std::printf("usage: hdmc_bench_paper [--step S] [--repeat R] [--jitter J] "
                        "[--structures ipp,ibp-first,...] (OBJ_DIR | sample)...\n");
            return a == "--help" ? 0 : 2;
        } else {
            inputs.push_back(a);
        }
    }
    std::printf(
        "| input | V | F | structure | step | v1 bytes | v4 bytes | v4/v1 bytes | v1 RMS "
        "| v4 RMS | same packets | v4/v1 encode time | v4/v1 decode time | v1 encode, decode "
        "s |%s\n"
        "|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|%s\n",
        jitter ? " v1 bytes, jittered steps | v4 bytes, jittered steps |" : "",
        jitter ? "---:|---:|" : "");
    for (const std::string& in : inputs) {
        hdmc::cli::Sequence s;
        if (in == "sample") {
            const uint32_t rings = 24, segments = 32, frames = 120;
            s.vertex_count = hdmc_sample_vertex_count(rings, segments);
            s.frame_count = frames;
            s.positions.resize(s.vertex_count * 3 * frames);
            s.indices.resize(hdmc_sample_triangle_count(rings, segments) * 3);
            hdmc_generate_sample(s.positions.data(), s.indices.data(), rings, segments, frames);
        } else {
            s = hdmc::cli::read_obj_sequence(in, true, 0);
        }
        std::string name = in.substr(in.find_last_of('/') + 1);
        for (const std::string& st : structures) {
            hdmc_encode_options o;
            hdmc_encode_options_default(&o);
            o.mode = HDMC_MODE_PAPER;
            o.step = step;
            // NAME-first: the structure with the first-order predictor.
            bool first = st.size() > 6 && st.compare(st.size() - 6, 6, "-first") == 0;
            o.structure = hdmc::cli::parse_structure(first ? st.substr(0, st.size() - 6) : st);
            if (first) o.predictor = HDMC_PREDICTOR_FIRST_ORDER;
            Run best[2];
            for (int r = 0; r < repeat; ++r) {
                for (int v = 0; v < 2; ++v) {
                    o.paper_version = v == 0 ? 1 : 4;
                    Run x = measure(s, o);
                    best[v].bytes = x.bytes;
                    best[v].rms = x.rms;
                    best[v].identical = x.identical;
                    best[v].stream.swap(x.stream);
                    best[v].encode_s = std::min(best[v].encode_s, x.encode_s);
                    best[v].decode_s = std::min(best[v].decode_s, x.decode_s);
                }
            }
            if (!best[0].identical || !best[1].identical) {
                std::fprintf(stderr, "%s %s: encoder reconstruction != decoder output\n",
                             name.c_str(), st.c_str());
                return 1;
            }
            // Whether the two encoders chose the same indices: packets equal after the header,
            // which differs in its version byte and CRC.
            const std::vector<uint8_t>&s1 = best[0].stream, &s4 = best[1].stream;
            bool same_packets =
                s1.size() == s4.size() && std::equal(s1.begin() + 40, s1.end(), s4.begin() + 40);
            std::string ranges;
            if (jitter) {
                for (int v = 0; v < 2; ++v) {
                    size_t lo = best[v].bytes, hi = best[v].bytes;
                    o.paper_version = v == 0 ? 1 : 4;
                    for (int j = 1; j <= jitter; ++j) {
                        o.step = step * (1 + j * std::ldexp(1.0, -40));
                        size_t b = measure(s, o).bytes;
                        lo = std::min(lo, b);
                        hi = std::max(hi, b);
                    }
                    o.step = step;
                    ranges += " " + std::to_string(lo) + " - " + std::to_string(hi) + " |";
                }
            }
            std::printf("| %s | %zu | %zu | %s | %g | %zu | %zu | %.4f | %.6g | %.6g | %s | %.3f | "
                        "%.3f | %.3f, %.3f |%s\n",
                        name.c_str(), s.vertex_count, s.frame_count, st.c_str(), step,
                        best[0].bytes, best[1].bytes, double(best[1].bytes) / best[0].bytes,
                        best[0].rms, best[1].rms, same_packets ? "yes" : "no",
                        best[1].encode_s / best[0].encode_s, best[1].decode_s / best[0].decode_s,
                        best[0].encode_s, best[0].decode_s, ranges.c_str());
            std::fflush(stdout);
        }
    }
    return 0;
}
