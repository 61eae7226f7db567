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
    ExpGolombModels escape;
    ContextModels() {
        for (auto& c : unary)
            for (auto& m : c)
                m = FrequencyModel(2);
    }
};

// The context of the index at (axis a, rank r) from the magnitudes coded before it. Spatial
// class: the mean magnitude of its earlier neighbours on the same axis (each capped at 16) in
// quarter steps, bucketed 0 | <3/4 | <5/4 | <9/4 | <17/4 | more, or 6 without neighbours. Axis
// class: 0 on the first axis, else 1 + min(magnitude of the same vertex on the previous axis, 2).
template <class Magnitude>
uint32_t context_of(const MeshPredictor& m, const Magnitude& magnitude, uint32_t a, uint32_t r) {
    const size_t V = m.vertex_count;
    uint32_t b = m.start[r], e = m.start[r + 1];
    uint32_t spatial = 6;
    if (b != e) {
        uint64_t s = 0;
        for (uint32_t i = b; i < e; ++i)
            s += std::min<uint64_t>(magnitude(a * V + m.before_rank[i]), 16);
        uint64_t s4 = 4 * s, n = e - b;
        spatial = s == 0        ? 0
                  : s4 < 3 * n  ? 1
                  : s4 < 5 * n  ? 2
                  : s4 < 9 * n  ? 3
                  : s4 < 17 * n ? 4
                                : 5;
    }
    uint32_t axis = a == 0 ? 0 : 1 + uint32_t(std::min<uint64_t>(magnitude((a - 1) * V + r), 2));
    return spatial * format::kContextAxisClasses + axis;
}

uint64_t abs_index(int64_t q) {
    return q < 0 ? uint64_t(0) - uint64_t(q) : uint64_t(q);
}

} // namespace

uint64_t encode_context_magnitudes(RangeEncoder& rc, const int64_t* q, const MeshPredictor& m) {
    ContextModels models;
    const uint32_t V = m.vertex_count;
    auto magnitude = [q](size_t i) { return abs_index(q[i]); };
    uint64_t symbols = 0;
    for (uint32_t a = 0; a < 3; ++a)
        for (uint32_t r = 0; r < V; ++r) {
            FrequencyModel* unary = models.unary[context_of(m, magnitude, a, r)];
            uint64_t mag = magnitude(size_t(a) * V + r);
            uint64_t ones = std::min<uint64_t>(mag, format::kContextEscape);
            for (uint64_t i = 0; i < ones; ++i)
                rc.encode(unary[std::min<uint64_t>(i, format::kContextPositions - 1)], 1);
            symbols += ones;
            if (mag < format::kContextEscape) {
                rc.encode(unary[std::min<uint64_t>(mag, format::kContextPositions - 1)], 0);
                ++symbols;
            } else {
                uint64_t e = mag - format::kContextEscape + 1;
                models.escape.put(rc, e);
                symbols += 2 * uint64_t(63 - __builtin_clzll(e)) + 1;
            }
        }
    return symbols;
}

bool decode_context_magnitudes(RangeDecoder& rc, uint64_t* mags, const MeshPredictor& m,
                               uint64_t* symbols) {
    ContextModels models;
    const uint32_t V = m.vertex_count;
    auto magnitude = [mags](size_t i) { return mags[i]; };
    uint64_t count = 0;
    for (uint32_t a = 0; a < 3; ++a)
        for (uint32_t r = 0; r < V; ++r) {
            FrequencyModel* unary = models.unary[context_of(m, magnitude, a, r)];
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
            mags[size_t(a) * V + r] = mag;
        }
    *symbols = count;
    return true;
}

} // namespace hdmc
