// Best-mode exploration probe (measurement only; nothing here is part of the codec).
//
// Re-implements paper-mode IPP on top of libhdmc's internal pieces (DCT, quantizer, Golomb-Rice
// frame codec, range coder, connectivity coder) so that variants can be measured closed loop:
//
//   --order identity|bfs|rcm|morton   vertex renumbering (same permutation for all frames)
//   --spatial dct|nbr                 dct: paper (1D DCT of the axis-reordered residual);
//                                     nbr: no transform; each vertex's temporal residual is
//                                     predicted by the mean of the decoded residuals of its
//                                     already-decoded mesh neighbours (BFS order), and the
//                                     prediction error is quantized (Stefanoski & Ostermann style)
//   --temporal zero|first|best        zero: paper; first: 2*rec[n-1]-rec[n-2]; best: per frame
//                                     the smaller payload of the two (signalled by the packet's
//                                     reference count, already expressible in format v1)
//   --steps A,B,...                   quantizer steps
//   --write DIR                       write the renumbered OBJ sequence (for `hdmc rd`) and exit
//
// Prints one CSV row per step:
//   variant,step,bytes,rms,est_a,est_b,est_band,est_ref,est_prev,est_refprev,first_frames
// bytes: exact stream size (header 40 + connectivity block + packets with their headers and CRCs,
// payload from the library's encode_frame_payload; identical to `hdmc encode` for
// identity/dct/zero). rms: sqrt(mean squared Euclidean vertex error) of the float
// reconstruction vs the input. est_*: ESTIMATES: the same stream with each range-coded body
// replaced by the exact adaptive code length (sum of -log2 p, rounded up to bytes per frame) of
// a context model over the same binarisation:
//   a: the paper's single {0,1,EOF} model (sanity check of the estimator against `bytes`)
//   b: first symbol of each index {0,1,EOF} in its own model, unary positions 1..7 one binary
//      model each, positions >= 8 shared, remainder bits one model per bit position
//   band: b, one set per frequency band floor(log2(i+1)/2) (8 bands)
//   ref: b, one set per min(|q_ref[i]|,2), q_ref the same coefficient in the reference frame
//   prev: b, one set per min(|q[i-1]|+|q[i-2]|,3) (already coded neighbours in coefficient order)
//   refprev: ref x prev (12 sets)
// Build: g++ -O2 -std=c++17 -ffp-contract=off -Ilib tools/experiments/probe.cpp build/libhdmc.a
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <queue>
#include <string>
#include <vector>

#include "connectivity.h"
#include "dct.h"
#include "framecodec.h"
#include "golomb.h"
#include "quantizer.h"

using namespace hdmc;

static bool natural_less(const std::string& a, const std::string& b) {
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (isdigit((unsigned char)a[i]) && isdigit((unsigned char)b[j])) {
            size_t i2 = i, j2 = j;
            while (i2 < a.size() && isdigit((unsigned char)a[i2])) ++i2;
            while (j2 < b.size() && isdigit((unsigned char)b[j2])) ++j2;
            unsigned long long x = std::stoull(a.substr(i, i2 - i)), y = std::stoull(b.substr(j, j2 - j));
            if (x != y) return x < y;
            i = i2, j = j2;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i, ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

struct Seq {
    size_t V = 0, F = 0;
    std::vector<float> pos;       // F*V*3
    std::vector<uint32_t> faces;  // 3T
};

static Seq load(const std::string& dir) {
    std::vector<std::string> names;
    DIR* d = opendir(dir.c_str());
    if (!d) { perror(dir.c_str()); exit(1); }
    while (dirent* e = readdir(d)) {
        std::string n = e->d_name;
        if (n.size() > 4 && n.substr(n.size() - 4) == ".obj") names.push_back(n);
    }
    closedir(d);
    std::sort(names.begin(), names.end(), natural_less);
    Seq s;
    for (size_t fi = 0; fi < names.size(); ++fi) {
        FILE* f = fopen((dir + "/" + names[fi]).c_str(), "r");
        char line[4096];
        size_t v = 0;
        while (fgets(line, sizeof line, f)) {
            if (line[0] == 'v' && line[1] == ' ') {
                char* p = line + 2;
                for (int a = 0; a < 3; ++a) s.pos.push_back(strtof(p, &p));
                ++v;
            } else if (fi == 0 && line[0] == 'f' && line[1] == ' ') {
                char* p = line + 2;
                for (int a = 0; a < 3; ++a) {
                    long x = strtol(p, &p, 10);
                    while (*p && *p != ' ' && *p != '\n') ++p;
                    s.faces.push_back(uint32_t(x - 1));
                }
            }
        }
        fclose(f);
        if (fi == 0) s.V = v;
        else if (v != s.V) { fprintf(stderr, "vertex count differs\n"); exit(1); }
    }
    s.F = names.size();
    return s;
}

static std::vector<std::vector<uint32_t>> adjacency(const Seq& s) {
    std::vector<std::vector<uint32_t>> adj(s.V);
    for (size_t t = 0; t + 2 < s.faces.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            uint32_t a = s.faces[t + e], b = s.faces[t + (e + 1) % 3];
            adj[a].push_back(b), adj[b].push_back(a);
        }
    for (auto& l : adj) {
        std::sort(l.begin(), l.end());
        l.erase(std::unique(l.begin(), l.end()), l.end());
    }
    return adj;
}

// order[r] = original vertex at new rank r
static std::vector<uint32_t> bfs_order(const std::vector<std::vector<uint32_t>>& adj, bool cm) {
    size_t V = adj.size();
    std::vector<uint32_t> order;
    std::vector<char> seen(V, 0);
    for (;;) {
        // seed: lowest unvisited (bfs) or unvisited vertex of minimum degree (Cuthill-McKee)
        long seed = -1;
        for (size_t v = 0; v < V; ++v)
            if (!seen[v] && (seed < 0 || (cm && adj[v].size() < adj[seed].size()))) seed = long(v);
        if (seed < 0) break;
        std::queue<uint32_t> q;
        q.push(uint32_t(seed));
        seen[seed] = 1;
        while (!q.empty()) {
            uint32_t v = q.front();
            q.pop();
            order.push_back(v);
            std::vector<uint32_t> nb;
            for (uint32_t w : adj[v]) if (!seen[w]) nb.push_back(w);
            if (cm) std::stable_sort(nb.begin(), nb.end(), [&](uint32_t a, uint32_t b) { return adj[a].size() < adj[b].size(); });
            for (uint32_t w : nb) seen[w] = 1, q.push(w);
        }
    }
    if (cm) std::reverse(order.begin(), order.end());
    return order;
}

static std::vector<uint32_t> morton_order(const Seq& s) {
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (size_t v = 0; v < s.V; ++v)
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], s.pos[v * 3 + a]), hi[a] = std::max(hi[a], s.pos[v * 3 + a]);
    std::vector<std::pair<uint64_t, uint32_t>> key(s.V);
    for (size_t v = 0; v < s.V; ++v) {
        uint64_t c = 0;
        uint32_t g[3];
        for (int a = 0; a < 3; ++a)
            g[a] = uint32_t(std::min(1023.0, std::floor(1024.0 * (s.pos[v * 3 + a] - lo[a]) / std::max(1e-30f, hi[a] - lo[a]))));
        for (int b = 9; b >= 0; --b)
            for (int a = 0; a < 3; ++a) c = (c << 1) | ((g[a] >> b) & 1);
        key[v] = {c, uint32_t(v)};
    }
    std::sort(key.begin(), key.end());
    std::vector<uint32_t> order(s.V);
    for (size_t r = 0; r < s.V; ++r) order[r] = key[r].second;
    return order;
}

static Seq permute(const Seq& s, const std::vector<uint32_t>& order) {
    Seq o = s;
    std::vector<uint32_t> rank(s.V);
    for (size_t r = 0; r < s.V; ++r) rank[order[r]] = uint32_t(r);
    for (size_t f = 0; f < s.F; ++f)
        for (size_t r = 0; r < s.V; ++r)
            for (int a = 0; a < 3; ++a) o.pos[(f * s.V + r) * 3 + a] = s.pos[(f * s.V + order[r]) * 3 + a];
    for (auto& x : o.faces) x = rank[x];
    return o;
}

// ------------------------------------------------------------------ adaptive code length
struct Model {
    uint32_t c[3];
    uint32_t n;
    explicit Model(uint32_t symbols = 2) : n(symbols) { c[0] = c[1] = 1; c[2] = symbols == 3; }
    double code(uint32_t s) {
        double tot = double(c[0]) + c[1] + c[2];
        double bits = -std::log2(c[s] / tot);
        if (++c[s] >= 0xffff) { c[0] = std::max(1u, c[0] / 2); c[1] = std::max(1u, c[1] / 2); }
        return bits;
    }
};

struct CtxSet {  // the binarisation of golomb_encode, contexts of estimator b
    Model first{3};
    Model unary[8];
    Model rem[64];
};

// Symbols of a Golomb-Rice quotient u, exactly as golomb_encode (unary, escape at 64)
static void binarise(std::vector<uint32_t>& sym, uint64_t u) {
    sym.clear();
    if (u < 64) {
        sym.assign(u, 1);
        sym.push_back(0);
        return;
    }
    sym.assign(64, 1);
    uint64_t e = u - 64 + 1;
    uint32_t len = 63 - uint32_t(__builtin_clzll(e));
    for (uint32_t i = 0; i < len; ++i) sym.push_back(1);
    sym.push_back(0);
    for (uint32_t i = len; i-- > 0;) sym.push_back(uint32_t(e >> i) & 1);
}

// mode 0: paper single model; 1: b; 2: band; 3: ref; 4: prev; 5: refprev
static double estimate_bits(const int64_t* q, const int64_t* qref, size_t n, uint32_t k, int mode) {
    size_t last = n;
    while (last > 0 && q[last - 1] == 0) --last;
    if (last == 0) return 0;  // nonzero flag clear: no body
    if (mode == 0) {
        Model m(3);
        double bits = 0;
        std::vector<uint32_t> sym;
        for (size_t i = 0; i < last; ++i) {
            uint64_t mag = uint64_t(std::llabs(q[i]));
            binarise(sym, mag >> k);
            for (uint32_t x : sym) bits += m.code(x);
            for (uint32_t b = k; b-- > 0;) bits += m.code(uint32_t(mag >> b) & 1);
        }
        return bits + m.code(2);
    }
    size_t sets = mode == 1 ? 1 : mode == 2 ? 8 : mode == 3 ? 3 : mode == 4 ? 4 : 12;
    std::vector<CtxSet> cs(sets);
    std::vector<uint32_t> sym;
    double bits = 0;
    for (size_t i = 0; i <= last; ++i) {
        size_t ctx = 0;
        int r = qref ? int(std::min<int64_t>(2, std::llabs(qref[i < n ? i : n - 1]))) : 0;
        int p = int(std::min<int64_t>(3, (i > 0 ? std::llabs(q[i - 1]) : 0) + (i > 1 ? std::llabs(q[i - 2]) : 0)));
        if (mode == 2) ctx = std::min<size_t>(7, size_t(std::floor(std::log2(double(i + 1)) / 2)));
        if (mode == 3) ctx = size_t(r);
        if (mode == 4) ctx = size_t(p);
        if (mode == 5) ctx = size_t(r * 4 + p);
        CtxSet& c = cs[ctx];
        if (i == last) { bits += c.first.code(2); break; }
        uint64_t mag = uint64_t(std::llabs(q[i])), u = mag >> k;
        binarise(sym, u);
        bits += c.first.code(sym[0]);
        for (size_t j = 1; j < sym.size(); ++j) bits += c.unary[std::min<size_t>(j, 7)].code(sym[j]);
        for (uint32_t b = k; b-- > 0;) bits += c.rem[b].code(uint32_t(mag >> b) & 1);
    }
    return bits;
}

static size_t varint_len(uint64_t v) { size_t n = 1; while (v >= 128) v >>= 7, ++n; return n; }

struct Result {
    size_t bytes = 0;
    double est[6] = {0, 0, 0, 0, 0, 0};
    double sq = 0;
    size_t first_frames = 0;
};

struct FrameOut {
    std::vector<int64_t> q;
    std::vector<double> rec;
    std::vector<uint8_t> payload;
    uint32_t k;
};

int main(int argc, char** argv) {
    if (argc < 2) { fprintf(stderr, "usage: probe SEQ_DIR [--order ..] [--spatial ..] [--temporal ..] --steps ..\n"); return 2; }
    std::string dir = argv[1], order = "identity", spatial = "dct", temporal = "zero", write;
    std::vector<double> steps;
    for (int i = 2; i + 1 < argc; i += 2) {
        std::string a = argv[i], v = argv[i + 1];
        if (a == "--order") order = v;
        else if (a == "--spatial") spatial = v;
        else if (a == "--temporal") temporal = v;
        else if (a == "--write") write = v;
        else if (a == "--steps") {
            char* p = &v[0];
            while (*p) { steps.push_back(strtod(p, &p)); if (*p == ',') ++p; }
        } else { fprintf(stderr, "unknown option %s\n", a.c_str()); return 2; }
    }
    Seq s = load(dir);
    auto adj0 = adjacency(s);
    if (order == "bfs") s = permute(s, bfs_order(adj0, false));
    else if (order == "rcm") s = permute(s, bfs_order(adj0, true));
    else if (order == "morton") s = permute(s, morton_order(s));
    else if (order != "identity") { fprintf(stderr, "bad order\n"); return 2; }
    const size_t V = s.V, F = s.F, n = 3 * V;

    if (!write.empty()) {
        for (size_t f = 0; f < F; ++f) {
            char name[64];
            snprintf(name, sizeof name, "/%05zu.obj", f + 1);
            FILE* o = fopen((write + name).c_str(), "w");
            if (!o) { perror("write"); return 1; }
            for (size_t v = 0; v < V; ++v)
                fprintf(o, "v %.9g %.9g %.9g\n", s.pos[(f * V + v) * 3], s.pos[(f * V + v) * 3 + 1], s.pos[(f * V + v) * 3 + 2]);
            for (size_t t = 0; t < s.faces.size(); t += 3)
                fprintf(o, "f %u %u %u\n", s.faces[t] + 1, s.faces[t + 1] + 1, s.faces[t + 2] + 1);
            fclose(o);
        }
        return 0;
    }

    // neighbour-prediction traversal: BFS from vertex 0 (decoder can recompute it from connectivity)
    auto adj = adjacency(s);
    std::vector<uint32_t> trav = bfs_order(adj, false), rank(V);
    for (size_t r = 0; r < V; ++r) rank[trav[r]] = uint32_t(r);
    std::vector<std::vector<uint32_t>> before(V);  // already-decoded neighbours
    for (size_t v = 0; v < V; ++v)
        for (uint32_t w : adj[v]) if (rank[w] < rank[v]) before[v].push_back(w);

    std::vector<uint8_t> conn;
    encode_connectivity(conn, s.faces.data(), s.faces.size(), uint32_t(s.V), false);
    const size_t fixed = 40 + varint_len(conn.size()) + conn.size() + 4;

    printf("variant,step,bytes,rms,est_a,est_b,est_band,est_ref,est_prev,est_refprev,first_frames\n");
    DctPlan dct(n);
    for (double step : steps) {
        Result R;
        R.bytes = fixed;
        for (int m = 0; m < 6; ++m) R.est[m] = double(fixed);
        std::vector<std::vector<double>> rec(F);
        std::vector<std::vector<int64_t>> qs(F);
        std::vector<uint64_t> sums(F, 0);
        std::vector<double> in(n), res(n), tmp(n);

        auto code_frame = [&](size_t f, const std::vector<double>& pred, uint32_t k, bool write_k) {
            FrameOut o;
            o.q.assign(n, 0);
            o.rec.assign(n, 0);
            for (size_t i = 0; i < n; ++i) res[i] = in[i] - pred[i];
            if (spatial == "dct") {
                dct.forward(tmp.data(), res.data());
                quantize(o.q.data(), tmp.data(), n, step);
                dequantize(tmp.data(), o.q.data(), n, step);
                dct.inverse(res.data(), tmp.data());
                for (size_t i = 0; i < n; ++i) o.rec[i] = pred[i] + res[i];
            } else {  // nbr: closed-loop neighbour prediction of the residual, vertex domain
                std::vector<double> rh(n, 0.0);
                for (size_t r = 0; r < V; ++r) {
                    uint32_t v = trav[r];
                    for (int a = 0; a < 3; ++a) {
                        double p = 0;
                        for (uint32_t w : before[v]) p += rh[a * V + w];
                        if (!before[v].empty()) p /= double(before[v].size());
                        double e = res[a * V + v] - p;
                        int64_t qi;
                        quantize(&qi, &e, 1, step);
                        o.q[a * V + r] = qi;
                        rh[a * V + v] = p + double(qi) * step;
                    }
                }
                for (size_t i = 0; i < n; ++i) o.rec[i] = pred[i] + rh[i];
            }
            uint64_t sum = 0;
            for (auto x : o.q) sum += uint64_t(std::llabs(x));
            o.k = write_k ? golomb_k(sum, n, step, HDMC_K_FROM_VALUES) : k;
            FrameCoding c{};
            c.k = o.k, c.write_k = write_k, c.separate_remainder = false;
            EntropyModels models;
            encode_frame_payload(o.payload, o.q.data(), n, c, models);
            (void)f;
            return o;
        };

        for (size_t f = 0; f < F; ++f) {
            for (size_t v = 0; v < V; ++v)
                for (int a = 0; a < 3; ++a) in[a * V + v] = double(s.pos[(f * V + v) * 3 + a]);
            std::vector<double> pred(n, 0.0);
            FrameOut best;
            uint32_t refs = 0;
            if (f == 0) best = code_frame(f, pred, 0, true);
            else {
                uint32_t k = golomb_k(sums[f - 1], n, step, HDMC_K_FROM_VALUES);
                pred = rec[f - 1];
                refs = 1;
                if (temporal != "first" || f < 2) best = code_frame(f, pred, k, false);
                if (temporal != "zero" && f >= 2) {
                    for (size_t i = 0; i < n; ++i) pred[i] = rec[f - 1][i] + (-1.0) * (rec[f - 2][i] - rec[f - 1][i]);
                    FrameOut alt = code_frame(f, pred, k, false);
                    if (temporal == "first" || alt.payload.size() + varint_len(f - 2) < best.payload.size())
                        best = std::move(alt), refs = 2, ++R.first_frames;
                }
            }
            // packet: type, index, refs, size, payload, crc
            size_t hdr = 1 + varint_len(f) + (refs >= 1 ? varint_len(f - 1) : 0) + (refs == 2 ? varint_len(f - 2) : 0);
            size_t pl = best.payload.size();
            R.bytes += hdr + varint_len(pl) + pl + 4;
            // estimates: replace the range-coded body
            size_t nz = 0;
            for (auto x : best.q) nz += x != 0;
            for (int m = 0; m < 6; ++m) {
                if (nz == 0) { R.est[m] += hdr + 1 + 1 + 4; continue; }
                double bits = estimate_bits(best.q.data(), f ? qs[f - 1].data() : nullptr, n, best.k, m);
                size_t body = size_t(std::ceil(bits / 8));
                size_t p2 = 1 + varint_len(body) + body + (nz + 7) / 8;
                R.est[m] += hdr + varint_len(p2) + p2 + 4;
            }
            for (size_t v = 0; v < V; ++v) {
                double e2 = 0;
                for (int a = 0; a < 3; ++a) {
                    double d = double(float(best.rec[a * V + v])) - double(s.pos[(f * V + v) * 3 + a]);
                    e2 += d * d;
                }
                R.sq += e2;
            }
            uint64_t sum = 0;
            for (auto x : best.q) sum += uint64_t(std::llabs(x));
            sums[f] = sum;
            rec[f] = std::move(best.rec);
            qs[f] = std::move(best.q);
            if (f >= 2) { rec[f - 2].clear(); rec[f - 2].shrink_to_fit(); qs[f - 2].clear(); qs[f - 2].shrink_to_fit(); }
        }
        printf("%s/%s/%s,%g,%zu,%.6g", order.c_str(), spatial.c_str(), temporal.c_str(), step, R.bytes,
               std::sqrt(R.sq / double(F * V)));
        for (int m = 0; m < 6; ++m) printf(",%.0f", R.est[m]);
        printf(",%zu\n", R.first_frames);
        fflush(stdout);
    }
    return 0;
}
