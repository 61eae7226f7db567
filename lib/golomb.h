// Adaptive Golomb-Rice binarisation of index magnitudes (paper section 2.4, eq. 2; Memon 1998).
// A magnitude |q| = n * 2^k + r is sent as n ones and a zero, then r in k bits, most significant
// first; each binary symbol goes through the adaptive range coder.
#pragma once

#include <cstddef>
#include <cstdint>

#include "format.h"
#include "hdmc.h"
#include "rangecoder.h"

namespace hdmc {

// k = max{0, ceil(log2(0.5 * avg))}, avg the mean over count indices of |q| (HDMC_K_FROM_INDICES)
// or of |q| * step (HDMC_K_FROM_VALUES, the literal reading). sum_abs is sum |q|. Exact: the
// comparison is done in integers (indices) or with one rounded product (values). Capped at
// format::kMaxGolombK.
uint32_t golomb_k(uint64_t sum_abs, size_t count, double step, hdmc_k_source source);

// The models a magnitude is coded with: unary (and, when shared, remainder) bits and EOF go
// through `symbols`; remainder bits go through `remainder` when it is not null.
struct GolombModels {
    FrequencyModel* symbols;
    FrequencyModel* remainder;
};

// Inline: they are the codec's hot loop, and the coder state must stay in registers.
inline void golomb_encode(RangeEncoder& rc, const GolombModels& m, uint64_t magnitude, uint32_t k) {
    uint64_t n = magnitude >> k;
    if (n < format::kUnaryEscape) {
        for (uint64_t i = 0; i < n; ++i)
            rc.encode(*m.symbols, format::kSymbol1);
        rc.encode(*m.symbols, format::kSymbol0);
    } else {
        for (uint32_t i = 0; i < format::kUnaryEscape; ++i)
            rc.encode(*m.symbols, format::kSymbol1);
        uint64_t e = n - format::kUnaryEscape + 1; // Exp-Golomb order 0 of the excess
        uint32_t len = 63 - uint32_t(__builtin_clzll(e));
        for (uint32_t i = 0; i < len; ++i)
            rc.encode(*m.symbols, format::kSymbol1);
        rc.encode(*m.symbols, format::kSymbol0);
        for (uint32_t i = len; i-- > 0;)
            rc.encode(*m.symbols, uint32_t(e >> i) & 1);
    }
    FrequencyModel& rm = m.remainder ? *m.remainder : *m.symbols;
    for (uint32_t i = k; i-- > 0;)
        rc.encode(rm, uint32_t(magnitude >> i) & 1);
}

// Decodes one magnitude whose first unary symbol `first` (0 or 1) has already been read.
// Returns false on an impossible code (an EOF inside a code, or an overlong escape).
inline bool golomb_decode(RangeDecoder& rc, const GolombModels& m, uint32_t first, uint32_t k,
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

// Exp-Golomb order 0 of e >= 1 with one adaptive binary model per prefix position and one per
// suffix bit position. Prefixes longer than kMaxExpGolombPrefix - 1 are rejected by get(), so
// every decoded value fits 64 bits.
constexpr uint32_t kMaxExpGolombPrefix = 64;
struct ExpGolombModels {
    FrequencyModel prefix[kMaxExpGolombPrefix + 1];
    FrequencyModel suffix[kMaxExpGolombPrefix];
    ExpGolombModels() {
        for (auto& m : prefix)
            m = FrequencyModel(2);
        for (auto& m : suffix)
            m = FrequencyModel(2);
    }
    void put(RangeEncoder& rc, uint64_t e) {
        uint32_t len = 63 - uint32_t(__builtin_clzll(e));
        for (uint32_t b = 0; b < len; ++b)
            rc.encode(prefix[b], 1);
        rc.encode(prefix[len], 0);
        for (uint32_t b = len; b-- > 0;)
            rc.encode(suffix[b], uint32_t(e >> b) & 1);
    }
    bool get(RangeDecoder& rc, uint64_t* e) {
        uint32_t len = 0;
        while (rc.decode(prefix[len]) == 1)
            if (++len > kMaxExpGolombPrefix - 1) return false;
        uint64_t v = 1;
        for (uint32_t b = len; b-- > 0;)
            v = (v << 1) | rc.decode(suffix[b]);
        *e = v;
        return true;
    }
};

} // namespace hdmc
