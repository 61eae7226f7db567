// Paper-mode determinism (format version 4, docs/FORMAT.md 5.5): the reference chain is exact
// binary64 arithmetic in the DCT domain, so a decoder with another inverse DCT reproduces every
// reconstruction bit for bit and its float output only within the per-frame conformance
// tolerance; version 1, which predicts from IDCT outputs, drifts apart instead.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dct.h"
#include "format.h"
#include "framecodec.h"
#include "golomb.h"
#include "hdmc.h"
#include "predict.h"
#include "reorder.h"
#include "test_util.h"

using namespace hdmc;

namespace {

using Idct = std::function<void(double* out, const double* in, size_t n)>;

void library_idct(double* out, const double* in, size_t n) {
    DctPlan plan(n);
    plan.inverse(out, in);
}

double norm2(const double* c, size_t n) {
    long double s = 0;
    for (size_t i = 0; i < n; ++i)
        s += (long double)c[i] * c[i];
    return double(std::sqrt(s));
}

// The error docs/FORMAT.md 5.5 allows a conforming IDCT in each binary64 output, for n
// coefficients of Euclidean norm `norm`.
double idct_error_bound(size_t n, double norm) {
    return (double(n) + 16) * std::ldexp(norm, -53);
}

// The conformance tolerance of docs/FORMAT.md 5.5 between two conforming decoders' float
// outputs a and b of one coordinate of such a frame.
double conformance_tolerance(float a, float b, size_t n, double norm) {
    return std::ldexp(std::max(std::fabs(double(a)), std::fabs(double(b))), -23) +
           2 * idct_error_bound(n, norm) + std::ldexp(1.0, -149);
}

// cos(pi j / (2n)) from a binary64 cosine of an argument in [0, pi/2]: j is reduced exactly.
double quarter_cos(size_t j, size_t n) {
    j %= 4 * n;
    if (j > 2 * n) j = 4 * n - j; // cos(2 pi - x) = cos x
    if (j > n) return -quarter_cos(2 * n - j, n);
    return std::cos(3.141592653589793 * double(j) / (2.0 * double(n)));
}

// The plainest correct IDCT: the N terms of each output summed in binary64, in order. FORMAT.md
// 5.5 proves its error bound for exactly this.
void direct_double_idct(double* out, const double* in, size_t n) {
    std::vector<double> c(4 * n);
    for (size_t j = 0; j < 4 * n; ++j)
        c[j] = quarter_cos(j, n);
    const double s0 = std::sqrt(1.0 / double(n)), s1 = std::sqrt(2.0 / double(n));
    for (size_t m = 0; m < n; ++m) {
        double acc = 0;
        for (size_t k = 0; k < n; ++k)
            acc += (k == 0 ? s0 : s1) * in[k] * c[(2 * m + 1) * k % (4 * n)];
        out[m] = acc;
    }
}

// About the worst a conforming IDCT may do: the (long-double) exact outputs moved by the error
// bound in a pseudo-random direction, less 2 2^-53 |C|_2 for the rounding of that sum.
void worst_conforming_idct(double* out, const double* in, size_t n) {
    dct_inverse_reference(out, in, n);
    double bound = (double(n) + 14) * std::ldexp(norm2(in, n), -53);
    uint64_t state = 0x9e3779b97f4a7c15u ^ n;
    for (size_t m = 0; m < n; ++m) {
        state = state * 6364136223846793005u + 1442695040888963407u;
        out[m] += (state >> 63) ? bound : -bound;
    }
}

struct MiniDecode {
    std::vector<float> positions; // frame-major, as hdmc_decode
    std::vector<double> held;     // per display frame, the N values later predictions read
};

// A paper-mode decoder written after docs/FORMAT.md 5 with the inverse DCT as a parameter. It
// shares only the entropy decoding (decode_frame_payload, golomb_k) with the library; packet
// fields come through the public API. Every product and sum goes through a volatile, so none
// can be fused into a multiply-add whatever the compiler flags: if the library's chain fused
// them, its reconstructions would differ from these.
MiniDecode mini_decode(const std::vector<uint8_t>& s, const Idct& idct) {
    MiniDecode out;
    hdmc_decoder* d = nullptr;
    REQUIRE(hdmc_decoder_create(&d, s.data(), s.size()) == HDMC_OK);
    const hdmc_stream_info info = *hdmc_decoder_info(d);
    REQUIRE(info.mode == HDMC_MODE_PAPER);
    const size_t V = info.vertex_count, N = 3 * V, F = info.frame_count;
    std::vector<hdmc_frame_info> packets(F);
    std::vector<std::pair<size_t, size_t>> payload(F); // by coding order
    for (uint32_t f = 0; f < F; ++f) {
        hdmc_frame_info fi;
        size_t offset = 0, size = 0;
        REQUIRE(hdmc_decoder_frame_info(d, f, &fi) == HDMC_OK);
        REQUIRE(hdmc_decoder_packet_range(d, f, &offset, &size) == HDMC_OK);
        packets[fi.coding_order] = fi;
        payload[fi.coding_order] = {offset + size - 4 - fi.payload_bytes, fi.payload_bytes};
    }
    hdmc_decoder_destroy(d);

    const bool carried = info.structure == HDMC_STRUCTURE_HMOCC;
    const bool coefficients = info.version >= 4;
    EntropyModels models(!carried);
    std::vector<uint64_t> sum(F, 0);
    std::vector<int64_t> q(N);
    std::vector<double> pred(N), residual(N), x(N);
    out.held.assign(F * N, 0.0);
    out.positions.assign(F * N, 0.0f);
    for (uint32_t p = 0; p < F; ++p) {
        const hdmc_frame_info& fi = packets[p];
        FrameCoding coding{};
        coding.write_k = fi.type == HDMC_FRAME_I;
        coding.separate_remainder = info.separate_remainder_model != 0;
        coding.k =
            coding.write_k ? 0 : golomb_k(sum[fi.references[0]], N, info.step, info.k_source);
        if (!carried) models.reset();
        uint32_t k = 0;
        FrameCounts counts;
        REQUIRE(decode_frame_payload(q.data(), N, s.data() + payload[p].first, payload[p].second,
                                     coding, models, &k, &counts) == HDMC_OK);
        for (int64_t v : q)
            sum[fi.index] += uint64_t(v < 0 ? -v : v);

        // 5.2: the prediction from the references' held values.
        const double* a = out.held.data() + size_t(fi.references[0]) * N;
        const double* b = out.held.data() + size_t(fi.references[1]) * N;
        volatile double w = 0;
        if (fi.reference_count == 2) {
            volatile double num = double(fi.index) - double(fi.references[0]);
            volatile double den = double(fi.references[1]) - double(fi.references[0]);
            w = num / den;
        }
        for (size_t i = 0; i < N; ++i) {
            if (fi.reference_count == 0) {
                pred[i] = 0;
            } else if (fi.reference_count == 1) {
                pred[i] = a[i];
            } else if (fi.type == HDMC_FRAME_B && info.bipred == HDMC_BIPRED_AVERAGE) {
                volatile double t = a[i] + b[i];
                pred[i] = 0.5 * t;
            } else {
                volatile double t = b[i] - a[i];
                volatile double u = w * t;
                pred[i] = a[i] + u;
            }
        }
        // 5.5: version 4 adds the dequantized indices in the coefficient domain and maps the
        // result to positions; version 1 adds their inverse DCT to the position prediction.
        double* rec = out.held.data() + size_t(fi.index) * N;
        for (size_t i = 0; i < N; ++i) {
            volatile double c = double(q[i]) * info.step;
            residual[i] = c;
        }
        if (coefficients) {
            for (size_t i = 0; i < N; ++i)
                rec[i] = pred[i] + residual[i];
            idct(x.data(), rec, N);
        } else {
            idct(x.data(), residual.data(), N);
            for (size_t i = 0; i < N; ++i)
                x[i] = rec[i] = pred[i] + x[i];
        }
        restore_axes(out.positions.data() + size_t(fi.index) * N, x.data(), V);
    }
    return out;
}

std::vector<float> library_decode(const std::vector<uint8_t>& s) {
    hdmc_stream_info info;
    REQUIRE(hdmc_read_info(&info, s.data(), s.size()) == HDMC_OK);
    std::vector<float> out(size_t(info.vertex_count) * 3 * info.frame_count);
    REQUIRE(hdmc_decode(out.data(), out.size(), s.data(), s.size()) == HDMC_OK);
    return out;
}

// What the library's decoder holds for every frame (hdmc_decoder_decode_reconstruction).
std::vector<double> library_held(const std::vector<uint8_t>& s) {
    hdmc_decoder* d = nullptr;
    REQUIRE(hdmc_decoder_create(&d, s.data(), s.size()) == HDMC_OK);
    const hdmc_stream_info* info = hdmc_decoder_info(d);
    size_t n = size_t(info->vertex_count) * 3;
    std::vector<double> held(n * info->frame_count);
    for (uint32_t f = 0; f < info->frame_count; ++f)
        REQUIRE(hdmc_decoder_decode_reconstruction(d, f, held.data() + f * n, n) == HDMC_OK);
    hdmc_decoder_destroy(d);
    return held;
}

std::vector<uint8_t> paper_stream(const Config& c, uint32_t version, const std::vector<float>& pos,
                                  const std::vector<uint32_t>& idx, uint32_t frames, double step,
                                  std::vector<float>* recon = nullptr) {
    hdmc_encode_options o = options_for(c, step);
    o.paper_version = version;
    std::vector<uint8_t> s;
    REQUIRE(encode(s, pos, idx, pos.size() / 3 / frames, frames, o, recon ? recon->data() : nullptr,
                   nullptr) == HDMC_OK);
    return s;
}

Config ltr_first_order() {
    Config c{"ltr4-first-order", HDMC_STRUCTURE_LTR, 1, 4};
    c.predictor = HDMC_PREDICTOR_FIRST_ORDER;
    return c;
}

struct Drift {
    double worst_ratio = 0;     // max over coordinates of |a - b| / conformance tolerance
    uint32_t frames_beyond = 0; // frames with a coordinate beyond the tolerance
    uint32_t frames_differing = 0;
    std::vector<double> per_frame; // max |a - b| per frame (inf when not finite)
};

// Compares two decodes frame by frame; norms are of the exact (version 4) coefficient frames.
Drift compare(const std::vector<float>& a, const std::vector<float>& b,
              const std::vector<double>& coefficients, size_t n, uint32_t frames) {
    Drift d;
    for (uint32_t f = 0; f < frames; ++f) {
        double norm = norm2(coefficients.data() + size_t(f) * n, n);
        double worst = 0, ratio = 0;
        bool differs = false;
        for (size_t i = 0; i < n; ++i) {
            float x = a[f * n + i], y = b[f * n + i];
            differs = differs || std::memcmp(&x, &y, sizeof x) != 0;
            double e =
                std::isfinite(x) && std::isfinite(y) ? std::fabs(double(x) - double(y)) : INFINITY;
            worst = std::max(worst, e);
            ratio = std::max(ratio, e / conformance_tolerance(x, y, n, norm));
        }
        d.per_frame.push_back(worst);
        d.worst_ratio = std::max(d.worst_ratio, ratio);
        d.frames_beyond += ratio > 1;
        d.frames_differing += differs;
    }
    return d;
}

} // namespace

TEST_CASE("paper mode writes version 4, and its decoder returns the exact coefficient chain") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 17;
    make_sample(pos, idx, 6, 8, frames);
    const size_t v = pos.size() / 3 / frames, n = 3 * v;
    for (const Config& c : all_configs()) {
        CAPTURE(c.name);
        std::vector<float> recon(pos.size());
        std::vector<uint8_t> s = paper_stream(c, 0, pos, idx, frames, 0.002, &recon);
        hdmc_stream_info info;
        REQUIRE(hdmc_read_info(&info, s.data(), s.size()) == HDMC_OK);
        CHECK(info.version == 4);
        CHECK(info.domain == HDMC_DOMAIN_COEFFICIENTS);
        std::vector<float> out = library_decode(s);
        // Encoder reconstruction == decoder output, bit for bit.
        CHECK(std::memcmp(out.data(), recon.data(), out.size() * sizeof(float)) == 0);
        // The output is the library's IDCT of the held coefficients, rounded to float.
        std::vector<double> held = library_held(s);
        std::vector<double> x(n);
        std::vector<float> frame(n);
        DctPlan plan(n);
        for (uint32_t f = 0; f < frames; ++f) {
            plan.inverse(x.data(), held.data() + f * n);
            restore_axes(frame.data(), x.data(), v);
            REQUIRE(std::memcmp(frame.data(), out.data() + f * n, n * sizeof(float)) == 0);
        }
    }
}

TEST_CASE("hdmc_decoder_decode_reconstruction: errors, and positions outside version 4") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    make_sample(pos, idx, 4, 6, 12);
    const size_t v = pos.size() / 3 / 12, n = 3 * v;
    std::vector<uint8_t> v1 = paper_stream(all_configs()[0], 1, pos, idx, 12, 0.002);
    hdmc_encode_options o = options_for(all_configs()[0], 0.002, HDMC_MODE_BEST);
    std::vector<uint8_t> best;
    REQUIRE(encode(best, pos, idx, v, 12, o, nullptr, nullptr) == HDMC_OK);
    for (const std::vector<uint8_t>* s : {&v1, &best}) {
        hdmc_decoder* d = nullptr;
        REQUIRE(hdmc_decoder_create(&d, s->data(), s->size()) == HDMC_OK);
        CHECK(hdmc_decoder_info(d)->domain == HDMC_DOMAIN_POSITIONS);
        std::vector<double> values(n);
        std::vector<float> frame(n);
        CHECK(hdmc_decoder_decode_reconstruction(d, 12, values.data(), n) ==
              HDMC_ERROR_FRAME_RANGE);
        CHECK(hdmc_decoder_decode_reconstruction(d, 0, values.data(), n - 1) ==
              HDMC_ERROR_BUFFER_TOO_SMALL);
        for (uint32_t f = 0; f < 12; ++f) {
            REQUIRE(hdmc_decoder_decode_reconstruction(d, f, values.data(), n) == HDMC_OK);
            REQUIRE(hdmc_decoder_decode_frame(d, f, frame.data(), n) == HDMC_OK);
            // Positions in axis order, whose float rounding is the output.
            for (size_t i = 0; i < v; ++i)
                for (size_t a = 0; a < 3; ++a)
                    REQUIRE(float(values[a * v + i]) == frame[i * 3 + a]);
        }
        hdmc_decoder_destroy(d);
    }
}

TEST_CASE("an independent decoder with the library's IDCT reproduces hdmc_decode bit for bit") {
    // Validates the test decoder (and the document it follows) before it is given another IDCT.
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 30;
    make_sample(pos, idx, 6, 8, frames);
    for (uint32_t version : {1u, 4u}) {
        for (const Config& c : all_configs()) {
            CAPTURE(c.name);
            CAPTURE(version);
            std::vector<uint8_t> s = paper_stream(c, version, pos, idx, frames, 0.002);
            MiniDecode m = mini_decode(s, library_idct);
            std::vector<float> out = library_decode(s);
            CHECK(std::memcmp(m.positions.data(), out.data(), out.size() * sizeof(float)) == 0);
            std::vector<double> held = library_held(s);
            CHECK(std::memcmp(m.held.data(), held.data(), held.size() * sizeof(double)) == 0);
        }
    }
}

TEST_CASE("version 4: another IDCT stays within the conformance tolerance; version 1 drifts") {
    // LTR/STR with first-order prediction is where version 1 diverged (issue 14): the STR chain
    // extrapolates with weight -1 from the LTR frame, so the error of one LTR period enters the
    // next (L - 1) times over. The other structures are checked alike.
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    const uint32_t frames = 240;
    make_sample(pos, idx, 6, 8, frames);
    const size_t n = pos.size() / frames;
    const double step = 0.002;
    const Idct direct = [](double* out, const double* in, size_t len) {
        dct_inverse_reference(out, in, len); // O(N^2), accumulated in long double
    };
    const std::vector<std::pair<const char*, Idct>> idcts = {
        {"long-double direct", direct},
        {"binary64 direct", direct_double_idct},
        {"worst conforming", worst_conforming_idct}};
    std::vector<Config> configs = all_configs();
    configs.push_back(ltr_first_order());
    for (const Config& c : configs) {
        CAPTURE(c.name);
        std::vector<uint8_t> s4 = paper_stream(c, 4, pos, idx, frames, step);
        std::vector<double> held = library_held(s4);
        std::vector<float> out = library_decode(s4);
        for (const auto& entry : idcts) {
            const char* idct_name = entry.first;
            const Idct& idct = entry.second;
            CAPTURE(idct_name);
            MiniDecode alt = mini_decode(s4, idct);
            // The reference chain does not depend on the IDCT at all.
            CHECK(std::memcmp(alt.held.data(), held.data(), held.size() * sizeof(double)) == 0);
            Drift d4 = compare(alt.positions, out, held, n, frames);
            CHECK(d4.frames_beyond == 0);
            CHECK(d4.worst_ratio <= 1);
            MESSAGE(std::string(c.name)
                    << " v4, " << std::string(idct_name) << " IDCT: " << d4.frames_differing
                    << " of " << frames << " frames differ in some bit; worst |diff| / tolerance "
                    << d4.worst_ratio << "; max |diff| frames 0-59 "
                    << *std::max_element(d4.per_frame.begin(), d4.per_frame.begin() + 60)
                    << ", frames 180-239 "
                    << *std::max_element(d4.per_frame.end() - 60, d4.per_frame.end()));
        }
    }

    // Version 1, the same input and step: the same IDCT difference accumulates down the chain.
    // (The tolerance's norms are those of the version-4 coefficient frames of the same input.)
    Config c = ltr_first_order();
    std::vector<uint8_t> s1 = paper_stream(c, 1, pos, idx, frames, step);
    std::vector<uint8_t> s4 = paper_stream(c, 4, pos, idx, frames, step);
    std::vector<double> norms_from = library_held(s4);
    for (const auto& entry : idcts) {
        const char* idct_name = entry.first;
        const Idct& idct = entry.second;
        CAPTURE(idct_name);
        Drift d1 =
            compare(mini_decode(s1, idct).positions, library_decode(s1), norms_from, n, frames);
        Drift d4 =
            compare(mini_decode(s4, idct).positions, library_decode(s4), norms_from, n, frames);
        uint32_t first = 0, past_step = 0;
        while (first < frames && d1.per_frame[first] == 0)
            ++first;
        while (past_step < frames && d1.per_frame[past_step] < step)
            ++past_step;
        MESSAGE("ltr4 first-order, "
                << std::string(idct_name) << " IDCT: v1 first differs at frame " << first
                << ", by more than the step from frame " << past_step << ", by "
                << d1.per_frame[frames - 1] << " at frame " << frames - 1 << "; v4 by at most "
                << *std::max_element(d4.per_frame.begin(), d4.per_frame.end()));
        CHECK(d1.frames_beyond > frames / 4);
        // Grown past the quantizer's own error: the two decoders show different animations.
        CHECK(past_step < frames);
        CHECK(d1.per_frame[frames - 1] > 1e3 * step);
        CHECK(d4.frames_beyond == 0);
        CHECK(*std::max_element(d4.per_frame.begin(), d4.per_frame.end()) < 1e-5);
    }
}

TEST_CASE("the library's IDCT meets the accuracy the conformance rule assumes") {
    // docs/FORMAT.md 5.5: |IDCT(C)[m] - exact[m]| <= (N + 16) 2^-53 |C|_2 for each output; the
    // long-double direct transform stands in for the exact one. The binary64 direct sum, for
    // which the document proves the bound, is measured alike.
    std::mt19937_64 rng(14);
    std::vector<size_t> lengths;
    for (size_t n = 1; n <= 70; ++n)
        lengths.push_back(n);
    for (size_t n : {78u, 97u, 127u, 150u, 366u, 509u, 1000u, 1021u, 2046u, 3000u, 3003u})
        lengths.push_back(n);
    double worst = 0, worst_direct = 0; // in units of 2^-53 |C|_2
    for (size_t n : lengths) {
        CAPTURE(n);
        for (int trial = 0; trial < 3; ++trial) {
            std::vector<double> c(n), fast(n), exact(n), direct(n);
            for (size_t k = 0; k < n; ++k) {
                // Smooth frames have decaying spectra; mix in full-range ones.
                double scale = trial == 0 ? 1.0 : trial == 1 ? 1.0 / (1.0 + double(k)) : 1e3;
                c[k] = scale * (double(rng() >> 11) * std::ldexp(1.0, -53) * 2 - 1);
            }
            DctPlan plan(n);
            plan.inverse(fast.data(), c.data());
            dct_inverse_reference(exact.data(), c.data(), n);
            direct_double_idct(direct.data(), c.data(), n);
            double norm = norm2(c.data(), n), bound = idct_error_bound(n, norm);
            for (size_t m = 0; m < n; ++m) {
                double e = std::fabs(fast[m] - exact[m]), ed = std::fabs(direct[m] - exact[m]);
                REQUIRE(e <= bound);
                REQUIRE(ed <= bound);
                worst = std::max(worst, e / std::ldexp(norm, -53));
                worst_direct = std::max(worst_direct, ed / std::ldexp(norm, -53));
            }
        }
    }
    MESSAGE("worst IDCT error: libhdmc " << worst << ", binary64 direct " << worst_direct
                                         << " x 2^-53 |C|_2");
}

TEST_CASE("predictions round every product and sum on their own (no fused multiply-add)") {
    // a + w (b - a) with w = 1/3 (a B frame between references 0 and 3, distance weights): find
    // values where a fused multiply-add would round differently, then ask predict_frame.
    std::mt19937_64 rng(5);
    const size_t n = 4096;
    std::vector<double> a(n), b(n), out(n), unfused(n);
    for (size_t i = 0; i < n; ++i) {
        a[i] = double(rng() >> 11) * std::ldexp(1.0, -53);
        b[i] = double(rng() >> 11) * std::ldexp(1.0, -50);
    }
    const uint32_t refs[2] = {0, 3};
    const double* recs[2] = {a.data(), b.data()};
    predict_frame(out.data(), n, 1, HDMC_FRAME_B, 2, refs, recs, HDMC_BIPRED_DISTANCE);
    volatile double w = 1.0 / 3.0;
    size_t fused_differs = 0;
    for (size_t i = 0; i < n; ++i) {
        volatile double d = b[i] - a[i];
        volatile double p = w * d;
        unfused[i] = a[i] + p;
        fused_differs += std::fma(w, d, a[i]) != unfused[i];
    }
    REQUIRE(fused_differs > 0); // the check below can tell the two apart
    CHECK(std::memcmp(out.data(), unfused.data(), n * sizeof(double)) == 0);
}

TEST_CASE("the version byte selects the mode-0 reconstruction; mode 1 reads alike in 3 and 4") {
    std::vector<float> pos;
    std::vector<uint32_t> idx;
    make_sample(pos, idx, 4, 6, 12);
    const size_t v = pos.size() / 3 / 12;
    auto with_version = [](std::vector<uint8_t> s, uint8_t version) {
        s[4] = version;
        refresh_checksums(s);
        return s;
    };
    // Mode 0 in versions 2 and 3 (never written, but valid) is version 1's spatial loop.
    std::vector<uint8_t> v1 = paper_stream(all_configs()[0], 1, pos, idx, 12, 0.002);
    std::vector<float> out1 = library_decode(v1);
    for (uint8_t version : {2, 3}) {
        std::vector<float> out = library_decode(with_version(v1, version));
        CHECK(std::memcmp(out.data(), out1.data(), out.size() * sizeof(float)) == 0);
    }
    // The same packets read as version 4 are coefficient-domain residuals: the decoder holds
    // coefficients, and (IPP, zero order: nothing amplifies) the output is version 1's up to
    // rounding, the two loops being one codec in exact arithmetic.
    hdmc_stream_info info;
    std::vector<uint8_t> as4 = with_version(v1, 4);
    REQUIRE(hdmc_read_info(&info, as4.data(), as4.size()) == HDMC_OK);
    CHECK(info.domain == HDMC_DOMAIN_COEFFICIENTS);
    std::vector<double> h1 = library_held(v1), h4 = library_held(as4);
    CHECK(std::memcmp(h1.data(), h4.data(), h1.size() * sizeof(double)) != 0);
    std::vector<float> out4 = library_decode(as4);
    for (size_t i = 0; i < out4.size(); ++i)
        REQUIRE(std::fabs(out4[i] - out1[i]) <= 1e-6);
    // Mode 1 has no DCT: version 4 changes nothing in it.
    hdmc_encode_options o = options_for(all_configs()[0], 0.002, HDMC_MODE_BEST);
    std::vector<uint8_t> best;
    REQUIRE(encode(best, pos, idx, v, 12, o, nullptr, nullptr) == HDMC_OK);
    REQUIRE(best[4] == 3);
    std::vector<uint8_t> best4 = with_version(best, 4);
    REQUIRE(hdmc_read_info(&info, best4.data(), best4.size()) == HDMC_OK);
    CHECK(info.domain == HDMC_DOMAIN_POSITIONS);
    std::vector<float> a = library_decode(best), b = library_decode(best4);
    CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}
