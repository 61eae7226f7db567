// Error metrics and Bjontegaard deltas; the contracts are in the "Metrics" section of hdmc.h.

#include "hdmc.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <new>
#include <vector>

namespace {

// Neumaier's compensated sum. A plain double sum of n non-negative terms drifts by up to
// n * eps relative (1e-9 at 1e7 vertex-frames); compensation keeps it near eps, so the metrics
// do not change in their last digits with the size or ordering of the sequence.
class CompensatedSum {
  public:
    void add(double x) {
        const double t = sum_ + x;
        if (std::fabs(sum_) >= std::fabs(x))
            carry_ += (sum_ - t) + x;
        else
            carry_ += (x - t) + sum_;
        sum_ = t;
    }
    double value() const { return sum_ + carry_; }

  private:
    double sum_ = 0.0;
    double carry_ = 0.0;
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

} // namespace

extern "C" hdmc_result hdmc_measure_error(hdmc_error_metrics* metrics, const float* original,
                                          const float* decoded, size_t vertex_count,
                                          size_t frame_count) {
    if (!metrics || !original || !decoded || vertex_count == 0 || frame_count == 0)
        return HDMC_ERROR_INVALID_ARGUMENT;
    // No buffer of more than SIZE_MAX floats can exist, so such counts are a caller mistake.
    if (vertex_count > SIZE_MAX / 3 / frame_count) return HDMC_ERROR_INVALID_ARGUMENT;

    CompensatedSum error_sum;     // ||A - A~||_F^2
    CompensatedSum deviation_sum; // ||A - E(A)||_F^2
    double max_sq = 0.0;
    double lo[3] = {kInf, kInf, kInf};
    double hi[3] = {-kInf, -kInf, -kInf};

    for (size_t f = 0; f < frame_count; ++f) {
        const float* orig = original + f * vertex_count * 3;
        const float* dec = decoded + f * vertex_count * 3;

        // Two passes over the frame (centroid, then deviations) rather than sum(x^2) - V * mean^2,
        // which cancels catastrophically when the mesh sits far from the origin.
        CompensatedSum axis_sum[3];
        for (size_t v = 0; v < vertex_count; ++v)
            for (size_t a = 0; a < 3; ++a)
                axis_sum[a].add(orig[v * 3 + a]);
        double centroid[3];
        for (size_t a = 0; a < 3; ++a)
            centroid[a] = axis_sum[a].value() / static_cast<double>(vertex_count);

        for (size_t v = 0; v < vertex_count; ++v) {
            double err_sq = 0.0;
            double dev_sq = 0.0;
            for (size_t a = 0; a < 3; ++a) {
                const double o = orig[v * 3 + a];
                const double e = static_cast<double>(dec[v * 3 + a]) - o;
                const double d = o - centroid[a];
                err_sq += e * e;
                dev_sq += d * d;
                lo[a] = std::min(lo[a], o);
                hi[a] = std::max(hi[a], o);
            }
            error_sum.add(err_sq);
            deviation_sum.add(dev_sq);
            max_sq = std::max(max_sq, err_sq);
        }
    }

    const double err = error_sum.value();
    const double dev = deviation_sum.value();
    const double samples = static_cast<double>(vertex_count) * static_cast<double>(frame_count);
    double diag_sq = 0.0;
    for (size_t a = 0; a < 3; ++a)
        diag_sq += (hi[a] - lo[a]) * (hi[a] - lo[a]);

    metrics->rms = std::sqrt(err / samples);
    metrics->rms_coordinate = std::sqrt(err / (3.0 * samples));
    metrics->max_error = std::sqrt(max_sq);
    metrics->bounding_box_diagonal = std::sqrt(diag_sq);
    // A mesh that collapses to its centroid in every frame has no variance to normalise by:
    // any error at all is then infinitely bad, no error is no error.
    if (dev > 0.0)
        metrics->kg = 100.0 * std::sqrt(err / dev);
    else
        metrics->kg = err > 0.0 ? kInf : (err == 0.0 ? 0.0 : kNaN);
    metrics->psnr = metrics->rms == 0.0
                        ? kInf
                        : 20.0 * std::log10(metrics->bounding_box_diagonal / metrics->rms);

    // std::min/std::max skip NaN silently; a NaN input must not produce plausible-looking
    // max_error or diagonal values next to a NaN rms.
    if (std::isnan(err) || std::isnan(dev)) {
        metrics->max_error = kNaN;
        metrics->bounding_box_diagonal = kNaN;
        metrics->psnr = kNaN;
    }
    return HDMC_OK;
}

extern "C" double hdmc_bits_per_vertex_frame(size_t bytes, size_t vertex_count,
                                             size_t frame_count) {
    // There is no error channel; NaN keeps an empty sequence from showing up as a real number
    // (0 or inf) in a results table.
    if (vertex_count == 0 || frame_count == 0) return kNaN;
    return 8.0 * static_cast<double>(bytes) /
           (static_cast<double>(vertex_count) * static_cast<double>(frame_count));
}

namespace {

struct Point {
    double x;
    double y;
};

// Builds one curve with x the interpolation abscissa (quality for BD-rate, log-rate for
// BD-quality) sorted ascending, so callers may list points in any order and quality may rise
// or fall with rate.
hdmc_result load_curve(std::vector<Point>& curve, const double* rate, const double* quality,
                       size_t count, size_t min_count, bool log_rate_is_x) {
    if (!rate || !quality || count < min_count) return HDMC_ERROR_INVALID_ARGUMENT;
    curve.resize(count);
    for (size_t i = 0; i < count; ++i) {
        if (!(rate[i] > 0.0) || !std::isfinite(rate[i]) || !std::isfinite(quality[i]))
            return HDMC_ERROR_INVALID_ARGUMENT;
        const double log_rate = std::log(rate[i]);
        curve[i] = log_rate_is_x ? Point{log_rate, quality[i]} : Point{quality[i], log_rate};
    }
    std::sort(curve.begin(), curve.end(), [](const Point& a, const Point& b) { return a.x < b.x; });
    // Checked after the log so that two rates too close to be told apart in log space are
    // rejected as well, instead of dividing by a zero-width interval.
    for (size_t i = 1; i < count; ++i)
        if (!(curve[i].x > curve[i - 1].x)) return HDMC_ERROR_INVALID_ARGUMENT;
    return HDMC_OK;
}

int sign(double v) {
    return (v > 0.0) - (v < 0.0);
}

// One-sided three-point end slope of Fritsch-Carlson PCHIP, limited so the end segment keeps
// the monotonicity of the data (as in the CTC sheet's pchipend and SciPy's PchipInterpolator).
double pchip_end_slope(double h0, double h1, double delta0, double delta1) {
    const double d = ((2.0 * h0 + h1) * delta0 - h0 * delta1) / (h0 + h1);
    if (sign(d) != sign(delta0)) return 0.0;
    if (sign(delta0) != sign(delta1) && std::fabs(d) > std::fabs(3.0 * delta0)) return 3.0 * delta0;
    return d;
}

// Exact integral over [lo, hi] of the PCHIP interpolant through curve; [lo, hi] must lie
// within the curve's abscissa range.
double pchip_integral(const std::vector<Point>& p, double lo, double hi) {
    const size_t n = p.size();
    std::vector<double> h(n - 1), delta(n - 1), d(n);
    for (size_t k = 0; k + 1 < n; ++k) {
        h[k] = p[k + 1].x - p[k].x;
        delta[k] = (p[k + 1].y - p[k].y) / h[k];
    }
    if (n == 2) {
        // Two points determine only a line; this is also what SciPy and the CTC sheet reduce to.
        d[0] = d[1] = delta[0];
    } else {
        for (size_t k = 1; k + 1 < n; ++k) {
            // Weighted harmonic mean of the neighbouring secants; zero at a local extremum,
            // which is what keeps the interpolant from overshooting the data.
            if (sign(delta[k - 1]) * sign(delta[k]) > 0) {
                const double w1 = 2.0 * h[k] + h[k - 1];
                const double w2 = h[k] + 2.0 * h[k - 1];
                d[k] = (w1 + w2) / (w1 / delta[k - 1] + w2 / delta[k]);
            } else {
                d[k] = 0.0;
            }
        }
        d[0] = pchip_end_slope(h[0], h[1], delta[0], delta[1]);
        d[n - 1] = pchip_end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    }

    CompensatedSum total;
    for (size_t k = 0; k + 1 < n; ++k) {
        // Integrate in the local coordinate s = x - x_k, where the segment is
        // y_k + d_k s + c s^2 + b s^3; local coordinates keep the powers small.
        const double s0 = std::max(p[k].x, lo) - p[k].x;
        const double s1 = std::min(p[k + 1].x, hi) - p[k].x;
        if (!(s1 > s0)) continue;
        const double c = (3.0 * delta[k] - 2.0 * d[k] - d[k + 1]) / h[k];
        const double b = (d[k] - 2.0 * delta[k] + d[k + 1]) / (h[k] * h[k]);
        auto primitive = [&](double s) {
            return s * (p[k].y + s * (d[k] / 2.0 + s * (c / 3.0 + s * (b / 4.0))));
        };
        total.add(primitive(s1) - primitive(s0));
    }
    return total.value();
}

// Exact integral over [lo, hi] of the least-squares cubic through curve (VCEG-M33). The fit is
// done in t = (x - centre) / half, t in [-1, 1], and by Householder QR rather than the normal
// equations: raw PSNR or log-rate powers up to x^3 make the Vandermonde matrix ill-conditioned
// and the normal equations would square that condition number.
bool cubic_integral(const std::vector<Point>& p, double lo, double hi, double& integral) {
    const size_t n = p.size();
    const double centre = 0.5 * (p.front().x + p.back().x);
    const double half = 0.5 * (p.back().x - p.front().x);
    std::vector<double> a(n * 4), y(n); // column-major n x 4
    for (size_t i = 0; i < n; ++i) {
        const double t = (p[i].x - centre) / half;
        a[i] = 1.0;
        a[n + i] = t;
        a[2 * n + i] = t * t;
        a[3 * n + i] = t * t * t;
        y[i] = p[i].y;
    }

    double r_diag[4];
    for (size_t k = 0; k < 4; ++k) {
        double* col = &a[k * n];
        double norm_sq = 0.0;
        for (size_t i = k; i < n; ++i)
            norm_sq += col[i] * col[i];
        const double norm = std::sqrt(norm_sq);
        if (!(norm > 0.0)) return false;
        // Reflect onto -sign(col[k]) * e_k so forming v = col - alpha e_k does not cancel.
        const double alpha = col[k] > 0.0 ? -norm : norm;
        col[k] -= alpha;
        double v_sq = 0.0;
        for (size_t i = k; i < n; ++i)
            v_sq += col[i] * col[i];
        auto reflect = [&](double* target) {
            double dot = 0.0;
            for (size_t i = k; i < n; ++i)
                dot += col[i] * target[i];
            const double scale = 2.0 * dot / v_sq;
            for (size_t i = k; i < n; ++i)
                target[i] -= scale * col[i];
        };
        for (size_t j = k + 1; j < 4; ++j)
            reflect(&a[j * n]);
        reflect(y.data());
        r_diag[k] = alpha;
    }

    double coef[4];
    for (size_t k = 4; k-- > 0;) {
        double s = y[k];
        for (size_t j = k + 1; j < 4; ++j)
            s -= a[j * n + k] * coef[j];
        coef[k] = s / r_diag[k];
    }
    if (!std::isfinite(coef[0]) || !std::isfinite(coef[1]) || !std::isfinite(coef[2]) ||
        !std::isfinite(coef[3]))
        return false;

    auto primitive = [&](double x) {
        const double t = (x - centre) / half;
        return t * (coef[0] + t * (coef[1] / 2.0 + t * (coef[2] / 3.0 + t * (coef[3] / 4.0))));
    };
    integral = half * (primitive(hi) - primitive(lo));
    return true;
}

// Mean of (curve b - curve a) over the overlap of their abscissa ranges.
hdmc_result bd_mean_difference(double& mean, const double* rate_a, const double* quality_a,
                               size_t count_a, const double* rate_b, const double* quality_b,
                               size_t count_b, hdmc_bd_method method, bool log_rate_is_x) {
    size_t min_count;
    switch (method) {
    case HDMC_BD_PCHIP:
        min_count = 2;
        break;
    case HDMC_BD_CUBIC:
        min_count = 4;
        break;
    default:
        return HDMC_ERROR_INVALID_ARGUMENT;
    }
    std::vector<Point> a, b;
    hdmc_result r = load_curve(a, rate_a, quality_a, count_a, min_count, log_rate_is_x);
    if (r != HDMC_OK) return r;
    r = load_curve(b, rate_b, quality_b, count_b, min_count, log_rate_is_x);
    if (r != HDMC_OK) return r;

    const double lo = std::max(a.front().x, b.front().x);
    const double hi = std::min(a.back().x, b.back().x);
    if (!(hi > lo)) return HDMC_ERROR_INVALID_ARGUMENT;

    double int_a, int_b;
    if (method == HDMC_BD_PCHIP) {
        int_a = pchip_integral(a, lo, hi);
        int_b = pchip_integral(b, lo, hi);
    } else if (!cubic_integral(a, lo, hi, int_a) || !cubic_integral(b, lo, hi, int_b)) {
        return HDMC_ERROR_INVALID_ARGUMENT;
    }
    mean = (int_b - int_a) / (hi - lo);
    if (!std::isfinite(mean)) return HDMC_ERROR_INVALID_ARGUMENT;
    return HDMC_OK;
}

// The C entry points must not let an exception out; only the vectors can throw.
template <typename F> hdmc_result no_throw(F&& body) {
    try {
        return body();
    } catch (const std::bad_alloc&) {
        return HDMC_ERROR_OUT_OF_MEMORY;
    } catch (...) {
        // std::length_error: a count larger than any vector can hold.
        return HDMC_ERROR_INVALID_ARGUMENT;
    }
}

} // namespace

extern "C" hdmc_result hdmc_bd_rate(double* result, const double* rate_a, const double* quality_a,
                                    size_t count_a, const double* rate_b, const double* quality_b,
                                    size_t count_b, hdmc_bd_method method) {
    if (!result) return HDMC_ERROR_INVALID_ARGUMENT;
    return no_throw([&] {
        double mean;
        const hdmc_result r = bd_mean_difference(mean, rate_a, quality_a, count_a, rate_b,
                                                 quality_b, count_b, method, false);
        // expm1 keeps the digits of small deltas that exp(mean) - 1 would cancel away.
        if (r == HDMC_OK) *result = std::expm1(mean) * 100.0;
        return r;
    });
}

extern "C" hdmc_result hdmc_bd_quality(double* result, const double* rate_a,
                                       const double* quality_a, size_t count_a,
                                       const double* rate_b, const double* quality_b,
                                       size_t count_b, hdmc_bd_method method) {
    if (!result) return HDMC_ERROR_INVALID_ARGUMENT;
    return no_throw([&] {
        double mean;
        const hdmc_result r = bd_mean_difference(mean, rate_a, quality_a, count_a, rate_b,
                                                 quality_b, count_b, method, true);
        if (r == HDMC_OK) *result = mean;
        return r;
    });
}
