#include "conceal.h"

#include <algorithm>
#include <cstring>

// Part of the reference chain every decoder must reproduce bit for bit (docs/FORMAT.md 5.2,
// 5.5): each product and sum is rounded on its own. The build passes -ffp-contract=off; this
// pragma keeps Clang from fusing multiply-adds even without it (GCC has no such pragma, hence
// the flag). tests/test_determinism.cpp fails if they are fused.
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

namespace hdmc {

ConcealSources choose_conceal_sources(hdmc_concealment concealment, uint32_t frame,
                                      const std::vector<uint32_t>& received,
                                      const std::vector<uint32_t>& position, uint32_t limit) {
    ConcealSources s;
    uint32_t wanted = concealment == HDMC_CONCEAL_EXTRAPOLATE ? 2 : 1;
    auto it = std::lower_bound(received.begin(), received.end(), frame);
    size_t later = size_t(it - received.begin());
    // Earlier frames in display order, nearest first.
    for (size_t i = later, seen = 0; i > 0 && seen < kConcealSearch && s.count < wanted; ++seen) {
        uint32_t g = received[--i];
        if (position[g] < limit) s.frames[s.count++] = g;
    }
    if (s.count > 0) return s;
    // Nothing earlier (the I frame itself is lost): the nearest later frame that does not
    // depend on this one is still closer to it than a zero frame.
    for (size_t i = later, seen = 0; i < received.size() && seen < kConcealSearch; ++i, ++seen) {
        uint32_t g = received[i];
        if (g != frame && position[g] < limit) {
            s.frames[s.count++] = g;
            break;
        }
    }
    return s;
}

void conceal_frame(double* out, size_t n, uint32_t frame, const ConcealSources& sources,
                   const double* const* reconstructions) {
    if (sources.count == 0) {
        std::memset(out, 0, n * sizeof(double));
        return;
    }
    const double* a = reconstructions[0];
    if (sources.count == 1) {
        std::memcpy(out, a, n * sizeof(double));
        return;
    }
    // Constant velocity through the two nearest decoded frames; f1 < f0 < frame.
    const double* b = reconstructions[1];
    double w = (double(frame) - double(sources.frames[0])) /
               (double(sources.frames[0]) - double(sources.frames[1]));
    for (size_t i = 0; i < n; ++i)
        out[i] = a[i] + w * (a[i] - b[i]);
}

} // namespace hdmc
