#include "golomb.h"

#include <cmath>

#include "format.h"

namespace hdmc {

uint32_t golomb_k(uint64_t sum_abs, size_t count, double step, hdmc_k_source source) {
    // ceil(log2(S / (2N))) <= k  <=>  S <= 2N * 2^k, so k is the least such k >= 0.
    uint32_t k = 0;
    if (source == HDMC_K_FROM_INDICES) {
        unsigned __int128 limit = (unsigned __int128)count * 2;
        while (k < format::kMaxGolombK && (unsigned __int128)sum_abs > (limit << k)) ++k;
    } else {
        double s = double(sum_abs) * step;
        double limit = double(count) * 2.0;
        while (k < format::kMaxGolombK && s > std::ldexp(limit, int(k))) ++k;
    }
    return k;
}

void golomb_encode(RangeEncoder& rc, const GolombModels& m, uint64_t magnitude, uint32_t k) {
    uint64_t n = magnitude >> k;
    if (n < format::kUnaryEscape) {
        for (uint64_t i = 0; i < n; ++i) rc.encode(*m.symbols, format::kSymbol1);
        rc.encode(*m.symbols, format::kSymbol0);
    } else {
        for (uint32_t i = 0; i < format::kUnaryEscape; ++i) rc.encode(*m.symbols, format::kSymbol1);
        uint64_t e = n - format::kUnaryEscape + 1; // Exp-Golomb order 0 of the excess
        uint32_t len = 63 - uint32_t(__builtin_clzll(e));
        for (uint32_t i = 0; i < len; ++i) rc.encode(*m.symbols, format::kSymbol1);
        rc.encode(*m.symbols, format::kSymbol0);
        for (uint32_t i = len; i-- > 0;) rc.encode(*m.symbols, uint32_t(e >> i) & 1);
    }
    FrequencyModel& rm = m.remainder ? *m.remainder : *m.symbols;
    for (uint32_t i = k; i-- > 0;) rc.encode(rm, uint32_t(magnitude >> i) & 1);
}

bool golomb_decode(RangeDecoder& rc, const GolombModels& m, uint32_t first, uint32_t k,
                   uint64_t* magnitude) {
    uint64_t n = 0;
    uint32_t s = first;
    while (s == format::kSymbol1) {
        if (++n == format::kUnaryEscape) break;
        s = rc.decode(*m.symbols);
    }
    if (s == format::kSymbolEof) return false;
    if (n == format::kUnaryEscape) {
        uint32_t len = 0;
        for (;;) {
            s = rc.decode(*m.symbols);
            if (s == format::kSymbol0) break;
            if (s == format::kSymbolEof || ++len > 61) return false;
        }
        uint64_t e = 1;
        for (uint32_t i = 0; i < len; ++i) {
            s = rc.decode(*m.symbols);
            if (s == format::kSymbolEof) return false;
            e = (e << 1) | s;
        }
        n = format::kUnaryEscape + e - 1;
    }
    if (k && n > (~uint64_t(0) >> k)) return false;
    uint64_t r = 0;
    FrequencyModel& rm = m.remainder ? *m.remainder : *m.symbols;
    for (uint32_t i = 0; i < k; ++i) {
        s = rc.decode(rm);
        if (s == format::kSymbolEof) return false;
        r = (r << 1) | s;
    }
    *magnitude = (n << k) | r;
    return true;
}

} // namespace hdmc
