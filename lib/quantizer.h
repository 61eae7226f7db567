// Unrestricted midtread quantizer (paper section 2.3, eq. 1): q = sgn(x) * floor(|x| / step + 0.5),
// x^ = q * step. Every real x has an index, so there is no overload distortion; the only limit is
// the index type, |q| < 2^62, far beyond any sensible step.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace hdmc {

constexpr double kMaxQuantizationIndex = 4611686018427387904.0; // 2^62

// Quantizes count values; returns false (leaving q partly written) when some |x| / step
// reaches 2^62 or x is not finite.
bool quantize(int64_t* q, const double* x, size_t count, double step);

// x^ = q * step.
void dequantize(double* x, const int64_t* q, size_t count, double step);

// One index (inline: the best-mode predictor quantizes index by index in closed loop).
inline bool quantize_one(int64_t* q, double x, double step) {
    double a = std::fabs(x) / step;
    if (!(a < kMaxQuantizationIndex)) return false;
    int64_t m = int64_t(std::floor(a + 0.5));
    *q = x < 0 ? -m : m;
    return true;
}
inline double dequantize_one(int64_t q, double step) {
    return double(q) * step;
}

// The step of a frame with step code c (format::kPayloadStepShift): step * 2^(c/4), from a table
// and an exact power of two so that every platform computes the same value.
double frame_step(double step, uint32_t code);

} // namespace hdmc
