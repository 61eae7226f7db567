#include "quantizer.h"

#include <cassert>
#include <cmath>

#include "format.h"

namespace hdmc {

bool quantize(int64_t* q, const double* x, size_t count, double step) {
    for (size_t i = 0; i < count; ++i) {
        // Dividing (not multiplying by the inverse) keeps eq. (1) exact at bin edges.
        double a = std::fabs(x[i]) / step;
        if (!(a < kMaxQuantizationIndex)) return false; // also rejects NaN
        int64_t m = int64_t(std::floor(a + 0.5));
        q[i] = x[i] < 0 ? -m : m;
    }
    return true;
}

void dequantize(double* x, const int64_t* q, size_t count, double step) {
    for (size_t i = 0; i < count; ++i)
        x[i] = double(q[i]) * step;
}

double frame_step(double step, uint32_t code) {
    assert(code <= format::kMaxStepCode);
    return std::ldexp(step * format::kStepScale[code % 4], int(code / 4));
}

} // namespace hdmc
