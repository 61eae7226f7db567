// simulate-loss: drops or corrupts frame packets of an .hdmc stream with a reproducible random
// pattern, decodes it with concealment, and measures the damage against the clean decode and
// the original (docs/FORMAT.md, "Damaged streams").
//
// The random pattern is SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014) seeded with the seed itself; uniform reals are the top 53 bits
// over 2^53. Packets are visited in stream (coding) order. Outside a burst, a burst of L lost
// packets starts at a packet with probability q = p / (L (1 - p) + p), which makes the
// long-run fraction of lost packets p for every L. The I frame's packet (the first) is
// protected unless --include-first, as the header is: losing it leaves nothing to conceal from.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "cli.h"
#include "commands.h"

namespace hdmc::cli {

namespace {

struct SplitMix64 {
    uint64_t state;
    uint64_t next() {
        uint64_t z = (state += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
};

struct Packet {
    uint32_t frame;
    size_t offset, size;
};

// Per-frame RMS: sqrt of the mean over vertices of the squared Euclidean error.
double frame_mse(const float* a, const float* b, size_t vertices) {
    double s = 0;
    for (size_t i = 0; i < vertices * 3; ++i) {
        double d = double(a[i]) - double(b[i]);
        s += d * d;
    }
    return s / double(vertices);
}

struct Trial {
    uint32_t lost_packets = 0;
    uint32_t affected = 0; // frames not bit-identical to the clean decode
    uint32_t status[3] = {0, 0, 0};
    double rms_clean = 0, rms_original = 0;
    std::vector<double> frame_rms_clean, frame_rms_original;
    std::vector<uint8_t> lost, frame_status;
    hdmc_damage_info damage{};
};

std::vector<double> parse_list(const std::string& s, const char* what) {
    std::vector<double> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) {
        char* end = nullptr;
        double v = std::strtod(item.c_str(), &end);
        if (item.empty() || *end) throw Error(std::string(what) + ": bad number '" + item + "'", 2);
        out.push_back(v);
    }
    return out;
}

} // namespace

int cmd_simulate_loss(int argc, char** argv) {
    CommandSpec spec{
        "simulate-loss",
        "IN.hdmc --loss-rate p [--burst L] [--seed N] [--conceal repeat|extrapolate] "
        "[--original FRAMES_DIR] [--json]",
        "Drops (or corrupts) frame packets of IN.hdmc at random with loss rate p in bursts of L "
        "packets, decodes the damaged stream with concealment, and reports per frame its status "
        "(exact, concealed, drifted) and RMS against the clean decode and, with --original, "
        "against the original; the frames affected per lost packet; and the RMS over the "
        "sequence. The pattern is SplitMix64 from the seed (reproducible); --trials K averages "
        "seeds N ... N+K-1. --loss-rate accepts a comma list (one run per rate).",
        {{"loss-rate", "p", "fraction of packets lost, in [0, 1) (or a comma list)"},
         {"burst", "L", "consecutive packets per loss event (default 1)"},
         {"seed", "N", "first seed (default 1)"},
         {"trials", "K", "seeds to average (default 1)"},
         {"conceal", "M", "repeat (default) or extrapolate"},
         {"damage", "D", "drop (remove the packet's bytes, default) or corrupt (flip one byte)"},
         {"drop-frames", "LIST", "lose exactly these display frames instead of random ones"},
         {"include-first", nullptr, "let the first (I frame) packet be lost too"},
         {"original", "FRAMES_DIR", "OBJ frames the stream was encoded from"},
         kMaxMemoryOption},
        1,
        1};
    Args args;
    if (!parse_args(spec, argc, argv, args)) return 0;
    if (!args.has("loss-rate") && !args.has("drop-frames"))
        throw Error("--loss-rate or --drop-frames is required", 2);
    std::vector<double> rates = parse_list(args.get("loss-rate", "0"), "--loss-rate");
    for (double p : rates)
        if (!(p >= 0 && p < 1)) throw Error("--loss-rate must be in [0, 1)", 2);
    uint32_t burst = args.count("burst", 1, 1, 1000000);
    uint32_t seed = args.count("seed", 1, 0, 0xffffffffu);
    uint32_t trials = args.count("trials", 1, 1, 100000);
    std::string conceal_name = args.get("conceal", "repeat");
    hdmc_concealment conceal;
    if (conceal_name == "repeat")
        conceal = HDMC_CONCEAL_REPEAT;
    else if (conceal_name == "extrapolate")
        conceal = HDMC_CONCEAL_EXTRAPOLATE;
    else
        throw Error("unknown --conceal '" + conceal_name + "' (repeat, extrapolate)", 2);
    std::string damage_name = args.get("damage", "drop");
    if (damage_name != "drop" && damage_name != "corrupt")
        throw Error("unknown --damage '" + damage_name + "' (drop, corrupt)", 2);
    bool corrupt = damage_name == "corrupt";
    bool include_first = args.flags.count("include-first") > 0;

    const std::string in = args.positional[0];
    const size_t max_memory = max_memory_from(args);
    std::vector<uint8_t> stream = read_file(in, max_memory);
    Sequence clean = decode_stream(stream, in, max_memory);
    hdmc_decoder* d = nullptr;
    hdmc_decoder_options budget = decoder_options(max_memory);
    hdmc_result r = hdmc_decoder_create_with_options(&d, stream.data(), stream.size(), &budget);
    if (r != HDMC_OK) throw Error(in + ": " + hdmc_result_message(r));
    const hdmc_stream_info info = *hdmc_decoder_info(d);
    const uint32_t F = info.frame_count;
    const size_t V = info.vertex_count, n = V * 3;
    std::vector<Packet> packets(F);
    std::vector<hdmc_frame_type> types(F);
    for (uint32_t f = 0; f < F; ++f) {
        hdmc_frame_info fi;
        hdmc_decoder_frame_info(d, f, &fi);
        types[f] = fi.type;
        Packet& p = packets[fi.coding_order];
        p.frame = f;
        hdmc_decoder_packet_range(d, f, &p.offset, &p.size);
    }
    hdmc_decoder_destroy(d);

    std::vector<uint32_t> drop_frames;
    if (args.has("drop-frames")) {
        for (double v : parse_list(args.get("drop-frames", ""), "--drop-frames")) {
            if (!(v >= 0 && v < F) || v != std::floor(v))
                throw Error("--drop-frames: no frame " + std::to_string(v), 2);
            drop_frames.push_back(uint32_t(v));
        }
        rates = {0};
        trials = 1;
    }

    Sequence original;
    bool have_original = args.has("original");
    if (have_original) {
        original = read_obj_sequence(args.get("original", ""), true, max_memory);
        if (original.vertex_count != V || original.frame_count != F)
            throw Error("--original has " + std::to_string(original.frame_count) + "x" +
                        std::to_string(original.vertex_count) + " frames x vertices, the stream " +
                        std::to_string(F) + "x" + std::to_string(V));
    }
    double clean_rms_original = NAN;
    if (have_original) {
        double s = 0;
        for (uint32_t f = 0; f < F; ++f)
            s += frame_mse(clean.positions.data() + f * n, original.positions.data() + f * n, V);
        clean_rms_original = std::sqrt(s / F);
    }

    auto run_trial = [&](double p, uint32_t trial_seed) {
        Trial t;
        t.lost.assign(F, 0);
        if (!drop_frames.empty()) {
            for (uint32_t f : drop_frames)
                t.lost[f] = 1;
        } else if (p > 0) {
            SplitMix64 rng{trial_seed};
            double q = p / (burst * (1 - p) + p);
            uint32_t left = 0; // packets still to lose in the current burst
            for (uint32_t i = 0; i < F; ++i) {
                if (left == 0 && rng.uniform() < q) left = burst;
                if (left > 0) {
                    --left;
                    if (i > 0 || include_first) t.lost[packets[i].frame] = 1;
                }
            }
        }
        // The damaged stream: lost packets removed, or one byte of each flipped.
        SplitMix64 bytes{trial_seed ^ 0x5eedull};
        std::vector<uint8_t> damaged;
        damaged.reserve(stream.size());
        damaged.insert(damaged.end(), stream.begin(), stream.begin() + packets[0].offset);
        for (const Packet& pk : packets) {
            size_t at = damaged.size();
            bool lost = t.lost[pk.frame];
            t.lost_packets += lost;
            if (lost && !corrupt) continue;
            damaged.insert(damaged.end(), stream.begin() + pk.offset,
                           stream.begin() + pk.offset + pk.size);
            if (lost) damaged[at + bytes.next() % pk.size] ^= uint8_t(1 + bytes.next() % 255);
        }
        hdmc_decoder_options o = decoder_options(max_memory);
        o.concealment = conceal;
        hdmc_decoder* dd = nullptr;
        hdmc_result res = hdmc_decoder_create_with_options(&dd, damaged.data(), damaged.size(), &o);
        if (res != HDMC_OK) throw Error(in + ": damaged stream: " + hdmc_result_message(res));
        std::vector<float> frame(n);
        double sum_clean = 0, sum_original = 0;
        t.frame_rms_clean.assign(F, 0);
        t.frame_rms_original.assign(F, NAN);
        t.frame_status.assign(F, 0);
        for (uint32_t f = 0; f < F; ++f) {
            res = hdmc_decoder_decode_frame(dd, f, frame.data(), frame.size());
            if (res != HDMC_OK) throw Error(in + ": concealment: " + hdmc_result_message(res));
            hdmc_frame_status st;
            hdmc_decoder_frame_status(dd, f, &st);
            t.frame_status[f] = uint8_t(st);
            ++t.status[st];
            const float* c = clean.positions.data() + f * n;
            double mc = frame_mse(frame.data(), c, V);
            t.affected += !std::equal(frame.begin(), frame.end(), c);
            sum_clean += mc;
            t.frame_rms_clean[f] = std::sqrt(mc);
            if (have_original) {
                double mo = frame_mse(frame.data(), original.positions.data() + f * n, V);
                sum_original += mo;
                t.frame_rms_original[f] = std::sqrt(mo);
            }
        }
        hdmc_decoder_damage(dd, &t.damage);
        hdmc_decoder_destroy(dd);
        t.rms_clean = std::sqrt(sum_clean / F);
        t.rms_original = have_original ? std::sqrt(sum_original / F) : NAN;
        return t;
    };

    auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    json runs = json::array();
    Progress progress("simulate-loss", rates.size() * trials, args.json);
    size_t done = 0;
    for (double p : rates) {
        std::vector<Trial> ts;
        for (uint32_t k = 0; k < trials; ++k) {
            ts.push_back(run_trial(p, seed + k));
            progress.update(++done);
        }
        double lost = 0, affected = 0, rc = 0, ro = 0, status[3] = {0, 0, 0};
        std::vector<double> frc(F, 0), fro(F, 0), flost(F, 0);
        for (const Trial& t : ts) {
            lost += t.lost_packets;
            affected += t.affected;
            rc += t.rms_clean;
            ro += t.rms_original;
            for (int i = 0; i < 3; ++i)
                status[i] += t.status[i];
            for (uint32_t f = 0; f < F; ++f) {
                frc[f] += t.frame_rms_clean[f];
                fro[f] += t.frame_rms_original[f];
                flost[f] += t.lost[f];
            }
        }
        double K = double(trials);
        json per_frame = json::array();
        for (uint32_t f = 0; f < F; ++f) {
            json j{{"index", f},
                   {"type", hdmc_frame_type_name(types[f])},
                   {"lost", flost[f] / K},
                   {"rms_vs_clean", frc[f] / K},
                   {"rms_vs_original", num(fro[f] / K)}};
            if (trials == 1) {
                static const char* names[] = {"exact", "concealed", "drifted"};
                j["status"] = names[ts[0].frame_status[f]];
            }
            per_frame.push_back(j);
        }
        json run{{"loss_rate", p},
                 {"packets_lost", lost / K},
                 {"frames_exact", status[0] / K},
                 {"frames_concealed", status[1] / K},
                 {"frames_drifted", status[2] / K},
                 {"frames_affected", affected / K},
                 {"frames_affected_per_loss", lost > 0 ? json(affected / lost) : json(nullptr)},
                 {"rms_vs_clean", rc / K},
                 {"rms_vs_original", num(ro / K)},
                 {"resyncs", ts[0].damage.resyncs},
                 {"per_frame", per_frame}};
        runs.push_back(run);
    }
    progress.finish();

    json head{{"input", in},
              {"frames", F},
              {"vertices", V},
              {"bytes", stream.size()},
              {"structure", hdmc_structure_name(info.structure)},
              {"ltr_period", info.ltr_period},
              {"b_frames", info.b_frames},
              {"conceal", conceal_name},
              {"damage", damage_name},
              {"burst", burst},
              {"seed", seed},
              {"trials", trials},
              {"clean_rms_vs_original", num(clean_rms_original)}};
    if (args.json) {
        json j = head;
        if (runs.size() == 1)
            j.update(runs[0]);
        else
            j["runs"] = runs;
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("%s: %u frames x %zu vertices, %s, %zu bytes; %s, conceal %s, burst %u, %u "
                "trial(s) from seed %u\n",
                in.c_str(), F, V, hdmc_structure_name(info.structure), stream.size(),
                damage_name.c_str(), conceal_name.c_str(), burst, trials, seed);
    if (have_original) std::printf("  clean decode: RMS %.6g vs original\n", clean_rms_original);
    for (const json& run : runs) {
        if (drop_frames.empty())
            std::printf("  loss %.4g:", double(run["loss_rate"]));
        else
            std::printf("  dropped frames:");
        std::printf(" %.2f packets lost, %.2f frames affected (%s per loss), "
                    "concealed %.2f, drifted %.2f; RMS %.6g vs clean",
                    double(run["packets_lost"]), double(run["frames_affected"]),
                    run["frames_affected_per_loss"].is_null()
                        ? "-"
                        : std::to_string(double(run["frames_affected_per_loss"])).c_str(),
                    double(run["frames_concealed"]), double(run["frames_drifted"]),
                    double(run["rms_vs_clean"]));
        if (have_original) std::printf(", %.6g vs original", double(run["rms_vs_original"]));
        std::printf("\n");
        if (trials == 1)
            for (const json& f : run["per_frame"])
                if (f["status"] != "exact")
                    std::printf("    frame %4d %-4s %-9s RMS %.6g vs clean\n", int(f["index"]),
                                std::string(f["type"]).c_str(), std::string(f["status"]).c_str(),
                                double(f["rms_vs_clean"]));
    }
    return 0;
}

} // namespace hdmc::cli
