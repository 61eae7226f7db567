#include <doctest/doctest.h>

#include "hdmc.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace {

doctest::Approx near(double expected, double tolerance = 1e-12) {
    return doctest::Approx(expected).epsilon(tolerance);
}

// Two frames of a right triangle, legs 4 along x and y, the second frame lifted by 2 in z.
// Every value is a small dyadic rational so the floats hold them exactly and the expected
// metrics can be worked out by hand.
// clang-format off
const std::vector<float> kTriangleOriginal = {
    0, 0, 0,  4, 0, 0,  0, 4, 0, // frame 0
    0, 0, 2,  4, 0, 2,  0, 4, 2, // frame 1
};
// Errors: f0 v1 (1.5, 2, 0), |e|^2 = 6.25; f1 v0 (1, 1, 0.5), |e|^2 = 2.25;
// f1 v2 (0.5, -0.5, 0), |e|^2 = 0.5; the other three vertices exact. Sum of squares 9.
const std::vector<float> kTriangleDecoded = {
    0,   0, 0,    5.5, 2, 0,  0,   4,   0,
    1,   1, 2.5,  4,   0, 2,  0.5, 3.5, 2,
};
// clang-format on

hdmc_error_metrics measure(const std::vector<float>& original, const std::vector<float>& decoded,
                           size_t vertex_count, size_t frame_count) {
    hdmc_error_metrics m{};
    REQUIRE(hdmc_measure_error(&m, original.data(), decoded.data(), vertex_count, frame_count) ==
            HDMC_OK);
    return m;
}

std::vector<double> scaled(const std::vector<double>& v, double factor) {
    std::vector<double> out(v);
    for (double& x : out)
        x *= factor;
    return out;
}

std::vector<double> shifted(const std::vector<double>& v, double offset) {
    std::vector<double> out(v);
    for (double& x : out)
        x += offset;
    return out;
}

std::vector<double> exp_of(const std::vector<double>& v) {
    std::vector<double> out(v);
    for (double& x : out)
        x = std::exp(x);
    return out;
}

double bd_rate(const std::vector<double>& ra, const std::vector<double>& qa,
               const std::vector<double>& rb, const std::vector<double>& qb,
               hdmc_bd_method method) {
    double r = std::numeric_limits<double>::quiet_NaN();
    REQUIRE(hdmc_bd_rate(&r, ra.data(), qa.data(), ra.size(), rb.data(), qb.data(), rb.size(),
                         method) == HDMC_OK);
    return r;
}

double bd_quality(const std::vector<double>& ra, const std::vector<double>& qa,
                  const std::vector<double>& rb, const std::vector<double>& qb,
                  hdmc_bd_method method) {
    double r = std::numeric_limits<double>::quiet_NaN();
    REQUIRE(hdmc_bd_quality(&r, ra.data(), qa.data(), ra.size(), rb.data(), qb.data(), rb.size(),
                            method) == HDMC_OK);
    return r;
}

// A plausible rate-distortion curve: kbit/s against PSNR and against RMS.
const std::vector<double> kRates = {100, 200, 400, 800, 1600};
const std::vector<double> kPsnr = {30.0, 33.5, 36.25, 38.5, 40.0};
const std::vector<double> kRms = {4.0, 2.5, 1.6, 1.1, 0.85};

const hdmc_bd_method kMethods[] = {HDMC_BD_PCHIP, HDMC_BD_CUBIC};

} // namespace

TEST_CASE("measure_error matches hand-computed RMS, max, KG and PSNR for two frames") {
    const hdmc_error_metrics m = measure(kTriangleOriginal, kTriangleDecoded, 3, 2);
    // Sum of squared vertex errors 9 over 6 vertex-frames: rms = sqrt(1.5).
    CHECK(m.rms == near(std::sqrt(1.5)));
    // The same 9 over 18 coordinates: sqrt(0.5).
    CHECK(m.rms_coordinate == near(std::sqrt(0.5)));
    CHECK(m.max_error == near(2.5));
    // Box [0,4] x [0,4] x [0,2]: sqrt(16 + 16 + 4) = 6.
    CHECK(m.bounding_box_diagonal == near(6.0));
    // 20 log10(6 / sqrt(1.5)) = 20 log10(sqrt(24)) = 10 log10(24).
    CHECK(m.psnr == near(10.0 * std::log10(24.0)));
    // Each frame's centroid is (4/3, 4/3, z); deviations (-4/3,-4/3), (8/3,-4/3), (-4/3,8/3)
    // give (32 + 80 + 80) / 9 = 64/3 per frame, 128/3 in all. KG = 100 sqrt(9 / (128/3)).
    CHECK(m.kg == near(100.0 * std::sqrt(27.0 / 128.0)));
}

TEST_CASE("rms_coordinate is rms over sqrt(3)") {
    // Irregular data from a fixed LCG so no axis or vertex is special.
    const size_t v = 57, f = 5;
    std::vector<float> original(v * f * 3), decoded(v * f * 3);
    uint32_t state = 12345;
    auto next = [&] {
        state = state * 1664525u + 1013904223u;
        return static_cast<float>(state >> 8) / static_cast<float>(1u << 24);
    };
    for (size_t i = 0; i < original.size(); ++i) {
        original[i] = 10.0f * next();
        decoded[i] = original[i] + 0.01f * (next() - 0.5f);
    }
    const hdmc_error_metrics m = measure(original, decoded, v, f);
    CHECK(m.rms > 0.0);
    CHECK(m.rms_coordinate == near(m.rms / std::sqrt(3.0)));
    CHECK(m.max_error >= m.rms);
}

TEST_CASE("KG of a centroid-only reconstruction is exactly 100") {
    // Centroids (2, 2, 1) and (1, 1, 0) are exact in float, so the reconstruction error and
    // the deviation from the centroid are the same numbers.
    // clang-format off
    const std::vector<float> original = {
        0, 0, 0,  4, 0, 0,  0, 4, 0,  4, 4, 4, // frame 0
        0, 0, 0,  2, 0, 0,  0, 2, 0,  2, 2, 0, // frame 1
    };
    // clang-format on
    std::vector<float> decoded;
    for (int i = 0; i < 4; ++i)
        decoded.insert(decoded.end(), {2, 2, 1});
    for (int i = 0; i < 4; ++i)
        decoded.insert(decoded.end(), {1, 1, 0});
    const hdmc_error_metrics m = measure(original, decoded, 4, 2);
    CHECK(m.kg == 100.0);
}

TEST_CASE("zero error gives rms 0, KG 0 and infinite PSNR") {
    const hdmc_error_metrics m = measure(kTriangleOriginal, kTriangleOriginal, 3, 2);
    CHECK(m.rms == 0.0);
    CHECK(m.rms_coordinate == 0.0);
    CHECK(m.max_error == 0.0);
    CHECK(m.kg == 0.0);
    CHECK(m.bounding_box_diagonal == near(6.0));
    CHECK(std::isinf(m.psnr));
    CHECK(m.psnr > 0.0);
}

TEST_CASE("KG does not depend on where the mesh sits") {
    // 2^20 keeps the dyadic coordinates and errors exact in float. A one-pass
    // sum(x^2) - V * mean^2 denominator loses about 1e-5 relative here.
    std::vector<float> original(kTriangleOriginal), decoded(kTriangleDecoded);
    for (float& x : original)
        x += 1048576.0f;
    for (float& x : decoded)
        x += 1048576.0f;
    const hdmc_error_metrics far = measure(original, decoded, 3, 2);
    CHECK(far.rms == near(std::sqrt(1.5)));
    CHECK(far.max_error == near(2.5));
    CHECK(far.bounding_box_diagonal == near(6.0));
    CHECK(far.kg == near(100.0 * std::sqrt(27.0 / 128.0), 1e-9));
}

TEST_CASE("RMS over millions of vertex-frames keeps full precision") {
    // Every vertex is off by the same vector, so the exact RMS is that vector's length. A plain
    // running double sum of 2e6 equal terms drifts by ~1e-11 relative.
    const size_t v = 250000, f = 8;
    const std::vector<float> original(v * f * 3, 0.0f);
    const std::vector<float> decoded(v * f * 3, 0.1f);
    const double e = 0.1f;
    const hdmc_error_metrics m = measure(original, decoded, v, f);
    CHECK(m.rms == near(std::sqrt(e * e + e * e + e * e), 1e-15));
}

TEST_CASE("KG of a mesh with no spread about its centroid is 0 or infinite") {
    // One vertex per frame is always at its centroid, so ||A - E(A)|| is 0.
    const std::vector<float> original = {1, 2, 3, 4, 5, 6};
    const std::vector<float> off = {1, 2, 3.5f, 4, 5, 6};
    CHECK(measure(original, original, 1, 2).kg == 0.0);
    const double kg = measure(original, off, 1, 2).kg;
    CHECK(std::isinf(kg));
    CHECK(kg > 0.0);
}

TEST_CASE("a NaN in the decoded positions shows in every error metric") {
    std::vector<float> decoded(kTriangleDecoded);
    decoded[4] = std::nanf("");
    const hdmc_error_metrics m = measure(kTriangleOriginal, decoded, 3, 2);
    CHECK(std::isnan(m.rms));
    CHECK(std::isnan(m.max_error));
    CHECK(std::isnan(m.kg));
    CHECK(std::isnan(m.psnr));
}

TEST_CASE("measure_error rejects zero counts and null pointers") {
    hdmc_error_metrics m{};
    const float* o = kTriangleOriginal.data();
    const float* d = kTriangleDecoded.data();
    CHECK(hdmc_measure_error(&m, o, d, 0, 2) == HDMC_ERROR_INVALID_ARGUMENT);
    CHECK(hdmc_measure_error(&m, o, d, 3, 0) == HDMC_ERROR_INVALID_ARGUMENT);
    CHECK(hdmc_measure_error(nullptr, o, d, 3, 2) == HDMC_ERROR_INVALID_ARGUMENT);
    CHECK(hdmc_measure_error(&m, nullptr, d, 3, 2) == HDMC_ERROR_INVALID_ARGUMENT);
    CHECK(hdmc_measure_error(&m, o, nullptr, 3, 2) == HDMC_ERROR_INVALID_ARGUMENT);
    CHECK(hdmc_measure_error(&m, o, d, SIZE_MAX / 2, 2) == HDMC_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("bits per vertex per frame is 8 * bytes / (V * F)") {
    CHECK(hdmc_bits_per_vertex_frame(1000, 100, 10) == 8.0);
    CHECK(hdmc_bits_per_vertex_frame(3, 2, 3) == 4.0);
    CHECK(hdmc_bits_per_vertex_frame(0, 2, 3) == 0.0);
    CHECK(std::isnan(hdmc_bits_per_vertex_frame(100, 0, 3)));
    CHECK(std::isnan(hdmc_bits_per_vertex_frame(100, 2, 0)));
}

TEST_CASE("BD-rate of a curve with every rate times 0.9 is -10 percent") {
    const std::vector<double> rates_b = scaled(kRates, 0.9);
    for (hdmc_bd_method method : kMethods) {
        CAPTURE(method);
        CHECK(bd_rate(kRates, kPsnr, rates_b, kPsnr, method) == near(-10.0));
        CHECK(bd_rate(kRates, kRms, rates_b, kRms, method) == near(-10.0));
    }
}

TEST_CASE("BD-rate of a curve with every rate times 1.25 is +25 percent") {
    const std::vector<double> rates_b = scaled(kRates, 1.25);
    for (hdmc_bd_method method : kMethods) {
        CAPTURE(method);
        CHECK(bd_rate(kRates, kPsnr, rates_b, kPsnr, method) == near(25.0));
        CHECK(bd_rate(kRates, kRms, rates_b, kRms, method) == near(25.0));
    }
}

TEST_CASE("BD points may come in any order") {
    // Reversed and interleaved orders of both curves, with a non-trivial b.
    const std::vector<double> rb = {90, 210, 380, 900, 1500};
    const std::vector<double> qb = {30.5, 33.0, 36.5, 39.0, 39.8};
    const std::vector<size_t> order = {3, 0, 4, 2, 1};
    std::vector<double> ra2, qa2, rb2, qb2;
    for (size_t i : order) {
        ra2.push_back(kRates[i]);
        qa2.push_back(kPsnr[i]);
        rb2.push_back(rb[i]);
        qb2.push_back(qb[i]);
    }
    for (hdmc_bd_method method : kMethods) {
        CAPTURE(method);
        const double rate = bd_rate(kRates, kPsnr, rb, qb, method);
        CHECK(rate != 0.0);
        CHECK(bd_rate(ra2, qa2, rb2, qb2, method) == near(rate));
        const double quality = bd_quality(kRates, kPsnr, rb, qb, method);
        CHECK(quality != 0.0);
        CHECK(bd_quality(ra2, qa2, rb2, qb2, method) == near(quality));
    }
}

TEST_CASE("swapping the curves inverts the BD deltas") {
    const std::vector<double> rb = {90, 210, 380, 900, 1500};
    const std::vector<double> qb = {30.5, 33.0, 36.5, 39.0, 39.8};
    for (hdmc_bd_method method : kMethods) {
        CAPTURE(method);
        const double ab = bd_rate(kRates, kPsnr, rb, qb, method);
        const double ba = bd_rate(rb, qb, kRates, kPsnr, method);
        // Mean log-rate differences negate, so the rate ratios multiply to one.
        CHECK((1.0 + ab / 100.0) * (1.0 + ba / 100.0) == near(1.0));
        CHECK(bd_quality(kRates, kPsnr, rb, qb, method) ==
              near(-bd_quality(rb, qb, kRates, kPsnr, method)));
    }
}

TEST_CASE("PCHIP BD-rate and BD-quality of a four-point pair match an exact computation") {
    // Curve a: (PSNR, ln rate) = (30, 0) (32, 1) (35, 3) (36, 4);
    // curve b: (31, 0) (33, 1/2) (34, 3) (38, 5).
    //
    // BD-rate, ln rate over PSNR. Curve a: h = 2, 3, 1; secants 1/2, 2/3, 1.
    //   interior slopes (w1 + w2) / (w1 / d0 + w2 / d1), w1 = 2 h1 + h0, w2 = h1 + 2 h0:
    //   d1 = 15 / (8 / (1/2) + 7 / (2/3)) = 30/53, d2 = 12 / (5 / (2/3) + 7 / 1) = 24/29;
    //   end slopes ((2 h0 + h1) d0 - h0 d1) / (h0 + h1): d0 = 13/30, d3 = 13/12.
    // Curve b: h = 2, 1, 4; secants 1/4, 5/2, 1/2: d1 = 1/2, d2 = 25/26, and both end formulas
    //   come out negative against a positive secant ((5/4 - 5) / 3 and (9/2 - 10) / 5), so the
    //   monotonicity limiter sets d0 = d3 = 0.
    // Over the overlap [31, 36]: integral a = 4431185/442656, b = 3019/312,
    //   mean (b - a) = -1922969/28772640, BD-rate = expm1(that) * 100 = -6.464884048641031 %.
    //
    // BD-quality, PSNR over ln rate, overlap [0, 4]: slopes a 13/6, 54/31, 27/23, 5/6;
    //   slopes b 23/5, 8/9, 54/79, 122/45; integral a = 3433175/25668, b = 22961063/170640,
    //   mean (b - a) = 97988419/486665280 = 0.2013466401383719.
    //
    // Computed in exact rationals (Python fractions.Fraction) from the Hermite basis form,
    // integrated by Simpson's rule on each piece between breakpoints (exact for cubics), so
    // neither the power-form coefficients nor the antiderivative of the library are reused.
    const std::vector<double> qa = {30, 32, 35, 36}, la = {0, 1, 3, 4};
    const std::vector<double> qb = {31, 33, 34, 38}, lb = {0, 0.5, 3, 5};
    const std::vector<double> ra = exp_of(la), rb = exp_of(lb);
    CHECK(bd_rate(ra, qa, rb, qb, HDMC_BD_PCHIP) == near(-6.464884048641031, 1e-10));
    CHECK(bd_quality(ra, qa, rb, qb, HDMC_BD_PCHIP) == near(0.2013466401383719, 1e-10));
}

TEST_CASE("PCHIP through two points is the straight line") {
    // ln rate linear in PSNR on both curves: a = (30, 0) (40, 1), b = (32, 0) (36, 1).
    // On [32, 36] a averages ln rate 0.4, b averages 0.5: BD-rate = expm1(0.1) * 100.
    const std::vector<double> ra = exp_of({0, 1}), qa = {30, 40};
    const std::vector<double> rb = exp_of({0, 1}), qb = {32, 36};
    CHECK(bd_rate(ra, qa, rb, qb, HDMC_BD_PCHIP) == near(std::expm1(0.1) * 100.0));
}

TEST_CASE("CUBIC BD-rate matches an exact least-squares computation") {
    // Four points each: the fit interpolates. Same data as the PCHIP case:
    //   a: ln rate = -263 + 1471/60 q - 31/40 q^2 + 1/120 q^3,
    //   b: ln rate = 226579/35 - 5733/10 q + 337/20 q^2 - 23/140 q^3;
    //   over [31, 36] integrals 955/96 and 3985/336, mean 257/672, BD-rate 46.58576183310237 %.
    // Five points each (a genuine least-squares fit):
    //   a = (30, 0) (32, 1) (34, 5/2) (36, 3) (38, 4), b = (31, 0) (33, 1/2) (35, 2) (37, 3)
    //   (39, 7/2). Fits -177/5 + 12/7 q - 1/56 q^2 (+ 0 q^3) and
    //   1426417/2240 - 3591/64 q + 731/448 q^2 - 1/64 q^3; over [31, 38] integrals 2029/120
    //   and 42649/3840, mean -22279/26880, BD-rate -56.34410429990646 %.
    // Computed in exact rationals (Python fractions.Fraction) by solving the normal equations
    // of the raw, unscaled monomial basis, so the library's scaled Householder QR is not
    // reused.
    const std::vector<double> qa = {30, 32, 35, 36}, ra = exp_of({0, 1, 3, 4});
    const std::vector<double> qb = {31, 33, 34, 38}, rb = exp_of({0, 0.5, 3, 5});
    CHECK(bd_rate(ra, qa, rb, qb, HDMC_BD_CUBIC) == near(46.58576183310237, 1e-9));

    const std::vector<double> qa5 = {30, 32, 34, 36, 38}, ra5 = exp_of({0, 1, 2.5, 3, 4});
    const std::vector<double> qb5 = {31, 33, 35, 37, 39}, rb5 = exp_of({0, 0.5, 2, 3, 3.5});
    CHECK(bd_rate(ra5, qa5, rb5, qb5, HDMC_BD_CUBIC) == near(-56.34410429990646, 1e-9));
}

TEST_CASE("BD-quality of curves offset by a constant quality is that offset") {
    for (hdmc_bd_method method : kMethods) {
        CAPTURE(method);
        CHECK(bd_quality(kRates, kPsnr, kRates, shifted(kPsnr, 0.75), method) == near(0.75));
        CHECK(bd_quality(kRates, kRms, kRates, shifted(kRms, -0.2), method) == near(-0.2));
    }
}

TEST_CASE("BD-quality accepts repeated quality values, which are ordinates there") {
    const std::vector<double> r = {100, 200, 400, 800}, q = {30, 33, 33, 36};
    CHECK(bd_quality(r, q, r, shifted(q, 1.0), HDMC_BD_PCHIP) == near(1.0));
}

TEST_CASE("BD functions reject invalid input and leave the result untouched") {
    const double ra[] = {100, 200, 400, 800};
    const double qa[] = {30, 33, 36, 38};
    const double q_dup[] = {30, 33, 33, 38};
    const double r_dup[] = {100, 200, 200, 800};
    const double r_zero[] = {0, 200, 400, 800};
    const double r_neg[] = {100, -200, 400, 800};
    const double q_far[] = {50, 53, 56, 58};
    const double q_touch[] = {38, 40, 42, 44};
    const double q_nan[] = {30, std::nan(""), 36, 38};
    auto rate = [](const double* r_a, const double* q_a, size_t n_a, const double* r_b,
                   const double* q_b, size_t n_b, hdmc_bd_method m) {
        double out = 123.0;
        const hdmc_result res = hdmc_bd_rate(&out, r_a, q_a, n_a, r_b, q_b, n_b, m);
        CHECK(out == 123.0);
        return res;
    };
    auto quality = [](const double* r_a, const double* q_a, size_t n_a, const double* r_b,
                      const double* q_b, size_t n_b, hdmc_bd_method m) {
        double out = 123.0;
        const hdmc_result res = hdmc_bd_quality(&out, r_a, q_a, n_a, r_b, q_b, n_b, m);
        CHECK(out == 123.0);
        return res;
    };
    const hdmc_result bad = HDMC_ERROR_INVALID_ARGUMENT;

    SUBCASE("too few points") {
        CHECK(rate(ra, qa, 1, ra, qa, 4, HDMC_BD_PCHIP) == bad);
        CHECK(rate(ra, qa, 4, ra, qa, 1, HDMC_BD_PCHIP) == bad);
        CHECK(rate(ra, qa, 3, ra, qa, 4, HDMC_BD_CUBIC) == bad);
        CHECK(quality(ra, qa, 4, ra, qa, 3, HDMC_BD_CUBIC) == bad);
        CHECK(quality(ra, qa, 0, ra, qa, 4, HDMC_BD_PCHIP) == bad);
    }
    SUBCASE("rate not positive") {
        CHECK(rate(r_zero, qa, 4, ra, qa, 4, HDMC_BD_PCHIP) == bad);
        CHECK(rate(ra, qa, 4, r_neg, qa, 4, HDMC_BD_CUBIC) == bad);
        CHECK(quality(r_zero, qa, 4, ra, qa, 4, HDMC_BD_PCHIP) == bad);
    }
    SUBCASE("duplicate abscissae") {
        CHECK(rate(ra, q_dup, 4, ra, qa, 4, HDMC_BD_PCHIP) == bad);
        CHECK(rate(ra, qa, 4, ra, q_dup, 4, HDMC_BD_CUBIC) == bad);
        CHECK(quality(r_dup, qa, 4, ra, qa, 4, HDMC_BD_PCHIP) == bad);
    }
    SUBCASE("no overlap") {
        CHECK(rate(ra, qa, 4, ra, q_far, 4, HDMC_BD_PCHIP) == bad);
        // Ranges that only touch have no interval to average over.
        CHECK(rate(ra, qa, 4, ra, q_touch, 4, HDMC_BD_PCHIP) == bad);
        const double r_far[] = {1e4, 2e4, 4e4, 8e4};
        CHECK(quality(ra, qa, 4, r_far, qa, 4, HDMC_BD_CUBIC) == bad);
    }
    SUBCASE("not finite") {
        CHECK(rate(ra, q_nan, 4, ra, qa, 4, HDMC_BD_PCHIP) == bad);
        const double r_inf[] = {100, 200, HUGE_VAL, 800};
        CHECK(quality(r_inf, qa, 4, ra, qa, 4, HDMC_BD_PCHIP) == bad);
    }
    // An out-of-range hdmc_bd_method is handled too, but cannot be made in C++ without
    // undefined behaviour (UBSan flags the enum load), so it is not exercised here.
    SUBCASE("null pointers") {
        CHECK(hdmc_bd_rate(nullptr, ra, qa, 4, ra, qa, 4, HDMC_BD_PCHIP) == bad);
        CHECK(hdmc_bd_quality(nullptr, ra, qa, 4, ra, qa, 4, HDMC_BD_PCHIP) == bad);
        CHECK(rate(nullptr, qa, 4, ra, qa, 4, HDMC_BD_PCHIP) == bad);
        CHECK(rate(ra, nullptr, 4, ra, qa, 4, HDMC_BD_PCHIP) == bad);
        CHECK(quality(ra, qa, 4, nullptr, qa, 4, HDMC_BD_CUBIC) == bad);
        CHECK(quality(ra, qa, 4, ra, nullptr, 4, HDMC_BD_CUBIC) == bad);
    }
    SUBCASE("the same inputs are accepted when valid") {
        double out = 123.0;
        CHECK(hdmc_bd_rate(&out, ra, qa, 4, ra, qa, 4, HDMC_BD_CUBIC) == HDMC_OK);
        CHECK(out == near(0.0));
    }
}
