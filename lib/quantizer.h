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

// Rate-distortion optimised rounding for the closed-loop predictor (best mode): the index of
// |x| / step - deadzone rounded to nearest, floored at 0, so values just above a midpoint go to
// the smaller, cheaper index. Each quantization error is at most (0.5 + deadzone) * step;
// deadzone 0 is eq. (1). Inline: the predictor quantizes index by index in closed loop. The decoder
// does not need to know (it only multiplies by step).
inline bool quantize_deadzone(int64_t* q, double x, double step, double deadzone) {
    double a = std::fabs(x) / step;
    if (!(a < kMaxQuantizationIndex)) return false;
    double m = std::floor(a + 0.5 - deadzone);
    *q = m <= 0 ? 0 : (x < 0 ? -int64_t(m) : int64_t(m));
    return true;
}
inline double dequantize_one(int64_t q, double step) {
    return double(q) * step;
}

// The step of a frame with step code c (format::kPayloadStepShift): step * 2^(c/4), from a table
// and an exact power of two so that every platform computes the same value.
double frame_step(double step, uint32_t code);

} // namespace hdmc
