#include "dct.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace {

// mt19937's output is fixed by the standard but uniform_real_distribution's is not, so inputs
// are converted by hand and are the same on every platform.
std::vector<double> random_signal(size_t n, uint32_t seed) {
    std::mt19937 gen(seed);
    std::vector<double> x(n);
    for (double& v : x)
        v = static_cast<double>(gen()) / 4294967296.0 * 2.0 - 1.0;
    return x;
}

double max_abs(const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v)
        m = std::fmax(m, std::fabs(x));
    return m;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
    REQUIRE(a.size() == b.size());
    double m = 0.0;
    for (size_t i = 0; i < a.size(); ++i)
        m = std::fmax(m, std::fabs(a[i] - b[i]));
    return m;
}

double energy(const std::vector<double>& v) {
    long double e = 0.0L;
    for (double x : v)
        e += static_cast<long double>(x) * x;
    return static_cast<double>(e);
}

std::vector<double> fast_forward(const std::vector<double>& x) {
    hdmc::DctPlan plan(x.size());
    std::vector<double> y(x.size());
    plan.forward(y.data(), x.data());
    return y;
}

std::vector<double> fast_inverse(const std::vector<double>& x) {
    hdmc::DctPlan plan(x.size());
    std::vector<double> y(x.size());
    plan.inverse(y.data(), x.data());
    return y;
}

std::vector<double> reference_forward(const std::vector<double>& x) {
    std::vector<double> y(x.size());
    hdmc::dct_forward_reference(y.data(), x.data(), x.size());
    return y;
}

std::vector<double> reference_inverse(const std::vector<double>& x) {
    std::vector<double> y(x.size());
    hdmc::dct_inverse_reference(y.data(), x.data(), x.size());
    return y;
}

// The fast path is within a few ulps of the long-double reference (about 1e-15 at N = 9090);
// this bound leaves two orders of magnitude of slack and is still ~1e6 times tighter than any
// scaling, sign or twiddle mistake would produce.
double tolerance(size_t n, double scale) {
    return 1e-14 * scale * std::log2(2.0 * double(n));
}

// One DCT-II coefficient straight from the definition, for spot checks at lengths where the
// O(N^2) reference would be slow.
double direct_coefficient(const std::vector<double>& x, size_t k) {
    const long double pi = 3.141592653589793238462643383279502884L;
    const size_t n = x.size();
    long double acc = 0.0L;
    for (size_t i = 0; i < n; ++i) {
        // The angle is reduced exactly in integers: pi (2i+1) k / (2N) mod 2 pi.
        const uint64_t t = (uint64_t(2 * i + 1) * k) % (4 * uint64_t(n));
        acc += x[i] * std::cos(pi * static_cast<long double>(t) / (2.0L * n));
    }
    const long double s = k == 0 ? std::sqrt(1.0L / n) : std::sqrt(2.0L / n);
    return static_cast<double>(acc * s);
}

void check_against_reference(size_t n) {
    CAPTURE(n);
    const std::vector<double> x = random_signal(n, static_cast<uint32_t>(7919 * n + 1));
    const double tol = tolerance(n, max_abs(x));
    CHECK(max_abs_diff(fast_forward(x), reference_forward(x)) <= tol);
    CHECK(max_abs_diff(fast_inverse(x), reference_inverse(x)) <= tol);
}

} // namespace

TEST_CASE("reference dct matches hand-computed coefficients") {
    // N = 2: [ (a+b)/sqrt2, (a-b)/sqrt2 ]; N = 3 worked out from the cosine table.
    const double a = 0.3, b = -1.7, c = 2.5;
    std::vector<double> y2 = reference_forward({a, b});
    CHECK(y2[0] == doctest::Approx((a + b) / std::sqrt(2.0)).epsilon(1e-15));
    CHECK(y2[1] == doctest::Approx((a - b) / std::sqrt(2.0)).epsilon(1e-15));
    std::vector<double> y3 = reference_forward({a, b, c});
    CHECK(y3[0] == doctest::Approx((a + b + c) / std::sqrt(3.0)).epsilon(1e-15));
    CHECK(y3[1] == doctest::Approx((a - c) / std::sqrt(2.0)).epsilon(1e-15));
    CHECK(y3[2] == doctest::Approx(std::sqrt(2.0 / 3.0) * (a / 2 - b + c / 2)).epsilon(1e-15));
    const std::vector<double> x3 = reference_inverse(y3);
    CHECK(x3[0] == doctest::Approx(a).epsilon(1e-14));
    CHECK(x3[1] == doctest::Approx(b).epsilon(1e-14));
    CHECK(x3[2] == doctest::Approx(c).epsilon(1e-14));
}

TEST_CASE("dct matches direct transform for small and smooth lengths") {
    for (size_t n : {1, 2, 3, 4, 5, 6, 7, 8, 9, 12, 14, 16, 30, 128, 210, 1000}) {
        check_against_reference(n);
    }
}

TEST_CASE("dct matches direct transform for prime lengths") {
    // 11..101 and 1009 use one Rader convolution; 23 and 1583 (1582 = 2*7*113) nest Rader
    // inside Rader; 47 takes the zero-padded convolution because 46 = 2*23 is not smooth.
    for (size_t n : {11, 13, 17, 23, 47, 97, 101, 1009, 1583}) {
        check_against_reference(n);
    }
}

TEST_CASE("dct matches direct transform for lengths with large prime factors") {
    // Even lengths run a half-length complex FFT, so 22 and 94 exercise primes 11 and 47 in the
    // packed path; 303 = 3*101 and 9090 = 2*3^2*5*101 mix small radices with Rader stages.
    for (size_t n : {22, 34, 94, 202, 303, 2 * 1583, 9090}) {
        check_against_reference(n);
    }
}

TEST_CASE("dct matches the definition at sampled coefficients for long lengths") {
    for (size_t n : {8712, 25293, 47490}) {
        CAPTURE(n);
        const std::vector<double> x = random_signal(n, static_cast<uint32_t>(n));
        const std::vector<double> y = fast_forward(x);
        for (size_t k : {size_t(0), size_t(1), size_t(2), n / 3, n / 2, n / 2 + 1, n - 2, n - 1}) {
            CAPTURE(k);
            CHECK(std::fabs(y[k] - direct_coefficient(x, k)) <= tolerance(n, max_abs(x)));
        }
    }
}

TEST_CASE("inverse dct undoes forward dct for long lengths with large prime factors") {
    // 25293 = 3*8431 and 47490 = 2*3*5*1583 nest Rader stages two deep.
    for (size_t n : {8712, 25293, 47490, 65536}) {
        CAPTURE(n);
        const std::vector<double> x = random_signal(n, static_cast<uint32_t>(n + 17));
        hdmc::DctPlan plan(n);
        std::vector<double> y(n), z(n);
        plan.forward(y.data(), x.data());
        plan.inverse(z.data(), y.data());
        CHECK(max_abs_diff(z, x) <= 1e-12 * max_abs(x));
        // And the other way round: forward is the inverse of inverse.
        plan.inverse(y.data(), x.data());
        plan.forward(z.data(), y.data());
        CHECK(max_abs_diff(z, x) <= 1e-12 * max_abs(x));
    }
}

TEST_CASE("dct is orthonormal: sum of squares is preserved") {
    for (size_t n : {1, 2, 5, 64, 97, 1009, 9090, 25293}) {
        CAPTURE(n);
        const std::vector<double> x = random_signal(n, static_cast<uint32_t>(3 * n));
        const double e = energy(x);
        CHECK(std::fabs(energy(fast_forward(x)) - e) <= 1e-13 * e);
        CHECK(std::fabs(energy(fast_inverse(x)) - e) <= 1e-13 * e);
    }
}

TEST_CASE("constant input has only a dc coefficient, equal to c*sqrt(N)") {
    const double c = -0.625;
    for (size_t n : {1, 2, 3, 101, 128, 9090, 25293}) {
        CAPTURE(n);
        const std::vector<double> x(n, c);
        const std::vector<double> y = fast_forward(x);
        const double tol = tolerance(n, std::fabs(c));
        CHECK(std::fabs(y[0] - c * std::sqrt(double(n))) <= tol * std::sqrt(double(n)));
        double rest = 0.0;
        for (size_t k = 1; k < n; ++k)
            rest = std::fmax(rest, std::fabs(y[k]));
        CHECK(rest <= tol);
        // The inverse of a pure dc spectrum is constant.
        std::vector<double> dc(n, 0.0);
        dc[0] = c * std::sqrt(double(n));
        CHECK(max_abs_diff(fast_inverse(dc), x) <= tol);
    }
}

TEST_CASE("dct plan is reusable and its results are bit-identical across calls and plans") {
    const size_t n = 9090;
    const std::vector<double> x = random_signal(n, 42);
    const std::vector<double> other = random_signal(n, 43);
    hdmc::DctPlan plan(n);
    CHECK(plan.length() == n);
    std::vector<double> y1(n), y2(n), z1(n), z2(n), scratch(n);
    plan.forward(y1.data(), x.data());
    plan.inverse(z1.data(), x.data());
    // Unrelated work in between must not leak through the plan's scratch buffers.
    plan.forward(scratch.data(), other.data());
    plan.inverse(scratch.data(), other.data());
    plan.forward(y2.data(), x.data());
    plan.inverse(z2.data(), x.data());
    CHECK(y1 == y2);
    CHECK(z1 == z2);
    hdmc::DctPlan fresh(n);
    fresh.inverse(z2.data(), x.data());
    CHECK(z1 == z2);
}
