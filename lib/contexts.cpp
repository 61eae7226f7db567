#include "contexts.h"

#include <algorithm>

#include "format.h"
#include "golomb.h"
#include "quantizer.h"

namespace hdmc {

namespace {

constexpr uint32_t kContexts = format::kContextSpatialClasses * format::kContextAxisClasses;

struct ContextModels {
    FrequencyModel unary[kContexts][format::kContextPositions];
    FrequencyModel sign[format::kSignContexts];
    ExpGolombModels escape;
    ContextModels() {
        for (auto& c : unary)
            for (auto& m : c)
                m = FrequencyModel(2);
        for (auto& m : sign)
            m = FrequencyModel(2);
    }
};

uint64_t abs_index(int64_t q) {
    return q < 0 ? uint64_t(0) - uint64_t(q) : uint64_t(q);
}

// The contexts of the index at (axis a, rank r), from the indices coded before it; one pass
// over its earlier neighbours serves both.
//
// Magnitude context = 4 * spatial + axis. Spatial class: the mean magnitude of the earlier
// neighbours on the same axis (each capped at 16) in quarter steps, bucketed
// 0 | <3/4 | <5/4 | <9/4 | <17/4 | more, or 6 without neighbours. Axis class: 0 on the first
// axis, else 1 + min(magnitude of the same vertex on the previous axis, 2).
//
// Sign context (non-zero indices). Prediction from the neighbours lags behind a moving region,
// so its errors share their sign with the neighbours' (measured: 0.64-0.87 bits per sign
// instead of 1). Neighbour class: the sum of the earlier neighbours' indices on the same axis,
// each clamped to [-2, 2], bucketed 0 | -1 | <= -2 | 1 | >= 2; axis class: the sign of the same
// vertex's index on the previous axis (0 | - | +; 0 on the first axis); magnitude class:
// min(|q| - 1, 2).
struct Contexts {
    uint32_t magnitude;
    uint32_t sign_base; // the sign context without its magnitude class
};

inline Contexts contexts_of(const MeshPredictor& m, const int64_t* q, uint32_t a, uint32_t r) {
    const size_t V = m.vertex_count;
    const int64_t* qa = q + a * V;
    uint32_t b = m.start[r], e = m.start[r + 1];
    uint64_t s = 0;
    int64_t sum = 0;
    for (uint32_t i = b; i < e; ++i) {
        int64_t x = qa[m.before_rank[i]];
        s += std::min<uint64_t>(abs_index(x), 16);
        sum += std::max<int64_t>(-2, std::min<int64_t>(2, x));
    }
    // Branch-free: the classes are close to random from one index to the next.
    uint64_t s4 = 4 * s, n = e - b;
    uint32_t spatial = n == 0 ? 6
                              : uint32_t(s != 0) + uint32_t(s4 >= 3 * n) + uint32_t(s4 >= 5 * n) +
                                    uint32_t(s4 >= 9 * n) + uint32_t(s4 >= 17 * n);
    int64_t previous = a ? q[(a - 1) * V + r] : 0;
    uint32_t axis = a == 0 ? 0 : 1 + uint32_t(std::min<uint64_t>(abs_index(previous), 2));
    static constexpr uint8_t kNeighbourClass[5] = {2, 1, 0, 3, 4}; // sum -2 .. 2
    uint32_t neighbours = kNeighbourClass[std::max<int64_t>(-2, std::min<int64_t>(2, sum)) + 2];
    uint32_t previous_sign = uint32_t(previous < 0) + 2 * uint32_t(previous > 0);
    return {spatial * format::kContextAxisClasses + axis, (neighbours * 3 + previous_sign) * 3};
}

inline uint32_t sign_context(const Contexts& c, uint64_t magnitude) {
    return c.sign_base + uint32_t(std::min<uint64_t>(magnitude - 1, 2));
}

} // namespace

uint64_t encode_context_indices(RangeEncoder& rc, const int64_t* q, const MeshPredictor& m) {
    ContextModels models;
    const uint32_t V = m.vertex_count;
    uint64_t symbols = 0;
    for (uint32_t a = 0; a < 3; ++a)
        for (uint32_t r = 0; r < V; ++r) {
            const Contexts c = contexts_of(m, q, a, r);
            FrequencyModel* unary = models.unary[c.magnitude];
            const size_t i = size_t(a) * V + r;
            uint64_t mag = abs_index(q[i]);
            uint64_t ones = std::min<uint64_t>(mag, format::kContextEscape);
            for (uint64_t j = 0; j < ones; ++j)
                rc.encode(unary[std::min<uint64_t>(j, format::kContextPositions - 1)], 1);
            symbols += ones;
            if (mag < format::kContextEscape) {
                rc.encode(unary[std::min<uint64_t>(mag, format::kContextPositions - 1)], 0);
                ++symbols;
            } else {
                uint64_t e = mag - format::kContextEscape + 1;
                models.escape.put(rc, e);
                symbols += 2 * uint64_t(63 - __builtin_clzll(e)) + 1;
            }
            if (mag) {
                rc.encode(models.sign[sign_context(c, mag)], q[i] < 0);
                ++symbols;
            }
        }
    return symbols;
}

bool decode_context_indices(RangeDecoder& coder, int64_t* q, const MeshPredictor& m,
                            uint64_t* symbols) {
    ContextModels models;
    // A copy whose address never escapes, so that the coder state stays in registers.
    RangeDecoder rc = coder;
    const uint32_t V = m.vertex_count;
    uint64_t count = 0;
    for (uint32_t a = 0; a < 3; ++a)
        for (uint32_t r = 0; r < V; ++r) {
            const Contexts c = contexts_of(m, q, a, r);
            FrequencyModel* unary = models.unary[c.magnitude];
            uint64_t mag = 0;
            while (mag < format::kContextEscape &&
                   rc.decode_as<2, true>(
                       unary[std::min<uint64_t>(mag, format::kContextPositions - 1)]))
                ++mag;
            count += mag + (mag < format::kContextEscape);
            if (mag == format::kContextEscape) {
                uint64_t e;
                if (!models.escape.get(rc, &e) || e >= uint64_t(kMaxQuantizationIndex))
                    return false;
                mag += e - 1;
                if (mag >= uint64_t(kMaxQuantizationIndex)) return false;
                count += 2 * uint64_t(63 - __builtin_clzll(e)) + 1;
            }
            int64_t v = int64_t(mag);
            if (mag) {
                if (rc.decode_as<2, true>(models.sign[sign_context(c, mag)])) v = -v;
                ++count;
            }
            q[size_t(a) * V + r] = v;
        }
    coder = rc;
    *symbols = count;
    return true;
}

} // namespace hdmc
