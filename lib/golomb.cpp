#include "golomb.h"

#include <cmath>

#include "format.h"

namespace hdmc {

uint32_t golomb_k(uint64_t sum_abs, size_t count, double step, hdmc_k_source source) {
    // ceil(log2(S / (2N))) <= k  <=>  S <= 2N * 2^k, so k is the least such k >= 0.
    uint32_t k = 0;
    if (source == HDMC_K_FROM_INDICES) {
        unsigned __int128 limit = (unsigned __int128)count * 2;
        while (k < format::kMaxGolombK && (unsigned __int128)sum_abs > (limit << k))
            ++k;
    } else {
        double s = double(sum_abs) * step;
        double limit = double(count) * 2.0;
        while (k < format::kMaxGolombK && s > std::ldexp(limit, int(k)))
            ++k;
    }
    return k;
}

} // namespace hdmc
