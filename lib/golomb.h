// Adaptive Golomb-Rice binarisation of index magnitudes (paper section 2.4, eq. 2; Memon 1998).
// A magnitude |q| = n * 2^k + r is sent as n ones and a zero, then r in k bits, most significant
// first; each binary symbol goes through the adaptive range coder.
#pragma once

#include <cstddef>
#include <cstdint>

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

void golomb_encode(RangeEncoder& rc, const GolombModels& m, uint64_t magnitude, uint32_t k);

// Decodes one magnitude whose first unary symbol `first` (0 or 1) has already been read.
// Returns false on an impossible code (an EOF inside a code, or an overlong escape).
bool golomb_decode(RangeDecoder& rc, const GolombModels& m, uint32_t first, uint32_t k,
                   uint64_t* magnitude);

} // namespace hdmc
