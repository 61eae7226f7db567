#include "contexts.h"

#include <algorithm>
#include <memory>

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

// The classes above, from s = the sum of min(|q|, 16) and sum = the sum of clamp(q, -2, 2) over
// the n earlier neighbours, and from the same vertex's index on the previous axis. Branch-free:
// the classes are close to random from one index to the next.
inline uint32_t spatial_class(uint64_t s, uint64_t n) {
    uint64_t s4 = 4 * s;
    return n == 0 ? 6
                  : uint32_t(s != 0) + uint32_t(s4 >= 3 * n) + uint32_t(s4 >= 5 * n) +
                        uint32_t(s4 >= 9 * n) + uint32_t(s4 >= 17 * n);
}
inline uint32_t neighbour_class(int64_t sum) {
    static constexpr uint8_t kNeighbourClass[5] = {2, 1, 0, 3, 4}; // sum -2 .. 2
    return kNeighbourClass[std::max<int64_t>(-2, std::min<int64_t>(2, sum)) + 2];
}
inline uint32_t axis_class(uint64_t previous_magnitude) {
    return 1 + uint32_t(std::min<uint64_t>(previous_magnitude, 2));
}
inline uint32_t previous_sign_class(int64_t previous) {
    return uint32_t(previous < 0) + 2 * uint32_t(previous > 0);
}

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
    int64_t previous = a ? q[(a - 1) * V + r] : 0;
    uint32_t axis = a == 0 ? 0 : axis_class(abs_index(previous));
    return {spatial_class(s, e - b) * format::kContextAxisClasses + axis,
            (neighbour_class(sum) * 3 + previous_sign_class(previous)) * 3};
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

namespace {

// The decoder's side of the models above, in a form built for speed: a rescaled binary model
// in two 32-bit counts (the count of ones is total - c0; rescaled totals stay below 2^17, inside
// the reciprocal table), decoded with the arithmetic of RangeDecoder::decode_as<2, true>.
struct BitModel {
    uint32_t c0 = 1, total = 2;
};

struct DecoderModels {
    BitModel unary[kContexts][format::kContextPositions];
    BitModel sign[format::kSignContexts];
    BitModel prefix[kMaxExpGolombPrefix + 1], suffix[kMaxExpGolombPrefix]; // ExpGolombModels
};

class BitDecoder {
  public:
    explicit BitDecoder(const RangeDecoder::State& s)
        : next_(s.next), end_(s.end), code_(s.code), range_(s.range), reciprocals_(kReciprocals) {}
    RangeDecoder::State state() const { return {next_, end_, code_, range_}; }

    uint32_t decode(BitModel& m) {
        uint64_t r = uint64_t((unsigned __int128)range_ * reciprocals_[m.total] >> 64);
        uint64_t b0 = r * m.c0;
        // The compiler makes a branch of this (measured faster than masks: most frames are
        // nearly all zeros, their symbols predictable).
        uint32_t one = code_ >= b0;
        code_ -= one ? b0 : 0;
        range_ = one ? range_ - b0 : b0;
        while (range_ < kBottom) {
            range_ <<= 8;
            code_ = ((code_ << 8) | (next_ == end_ ? 0 : *next_++)) & kMask;
        }
        m.c0 += one ^ 1;
        ++m.total;
        if (__builtin_expect(m.c0 >= 0xffff || m.total - m.c0 >= 0xffff, 0)) {
            uint32_t c1 = m.total - m.c0;
            m.c0 = m.c0 / 2 ? m.c0 / 2 : 1;
            c1 = c1 / 2 ? c1 / 2 : 1;
            m.total = m.c0 + c1;
        }
        return one;
    }

  private:
    static constexpr uint64_t kBottom = uint64_t(1) << 48;
    static constexpr uint64_t kMask = (uint64_t(1) << 56) - 1;
    const uint8_t* next_;
    const uint8_t* end_;
    uint64_t code_, range_;
    const uint64_t* reciprocals_;
};

// ExpGolombModels::get.
__attribute__((noinline)) bool decode_escape(BitDecoder& d, DecoderModels& models, uint64_t* e) {
    uint32_t len = 0;
    while (d.decode(models.prefix[len]) == 1)
        if (++len > kMaxExpGolombPrefix - 1) return false;
    uint64_t v = 1;
    for (uint32_t b = len; b-- > 0;)
        v = (v << 1) | d.decode(models.suffix[b]);
    *e = v;
    return true;
}

// contexts_of() as tables of what the decoder packs per rank (see decode_axis), so that a
// context costs two loads instead of a dozen compares. Both hold a context's two parts side by
// side: bits 0-7 go into the magnitude context, bits 8-15 into the sign context's base.
// The neighbours' part of a context in the tables' packing.
inline uint16_t neighbour_context(uint64_t s, uint64_t n, int64_t sum) {
    return uint16_t(spatial_class(s, n) * format::kContextAxisClasses | (neighbour_class(sum) * 9)
                                                                            << 8);
}

struct ContextTables {
    // Earlier neighbours: [n][sum of (clamp(q, -2, 2) + 2)][sum of min(|q|, 16)], n <= kPadded.
    uint16_t neighbours[MeshPredictor::kPadded + 1][4 * MeshPredictor::kPadded + 1]
                       [16 * MeshPredictor::kPadded + 1];
    // The same vertex on the previous axis: [clamp(q, -2, 2) + 2][min(|q|, 16)].
    uint16_t previous[5][17];
    ContextTables() {
        for (uint32_t n = 0; n <= MeshPredictor::kPadded; ++n)
            for (uint32_t c = 0; c <= 4 * MeshPredictor::kPadded; ++c)
                for (uint32_t s = 0; s <= 16 * MeshPredictor::kPadded; ++s)
                    neighbours[n][c][s] = neighbour_context(s, n, int64_t(c) - 2 * int64_t(n));
        // c - 2 has the sign of the previous index.
        for (uint32_t c = 0; c < 5; ++c)
            for (uint32_t mag = 0; mag <= 16; ++mag)
                previous[c][mag] =
                    uint16_t(axis_class(mag) | (previous_sign_class(int64_t(c) - 2) * 3) << 8);
    }
};

// One axis of decode_context_indices. contexts_of() restated over w, the indices of the axis
// decoded so far packed as min(|q|, 16) + (clamp(q, -2, 2) + 2) * 2^16 per rank (w[V] = 0 for
// the padding), so that the first MeshPredictor::kPadded neighbours are summed without a loop.
template <uint32_t A>
bool decode_axis(BitDecoder& d, DecoderModels& models, int64_t* q, const MeshPredictor& m,
                 uint32_t* w, const ContextTables& tables, uint64_t* symbols, uint64_t* nonzero) {
    constexpr uint32_t kPadded = MeshPredictor::kPadded;
    static_assert(kPadded == 4, "the sum below");
    const uint32_t V = m.vertex_count;
    int64_t* qa = q + size_t(A) * V;
    const uint32_t* padded = m.before_padded.data();
    const uint32_t* start = m.start.data();
    uint64_t count = 0, signs = 0;
    for (uint32_t r = 0; r < V; ++r) {
        const uint32_t* nb = padded + size_t(r) * kPadded;
        uint32_t acc = (w[nb[0]] + w[nb[1]]) + (w[nb[2]] + w[nb[3]]);
        uint32_t b = start[r], e = start[r + 1];
        uint32_t n = e - b;
        uint32_t context;
        if (__builtin_expect(n <= kPadded, 1)) {
            context = tables.neighbours[n][acc >> 16][acc & 0xffff];
        } else {
            // More earlier neighbours than the tables cover (rare): as contexts_of().
            uint64_t s = acc & 0xffff;
            int64_t sum = int64_t(acc >> 16) - 2 * int64_t(kPadded);
            for (uint32_t i = b + kPadded; i < e; ++i) {
                int64_t x = qa[m.before_rank[i]];
                s += std::min<uint64_t>(abs_index(x), 16);
                sum += std::max<int64_t>(-2, std::min<int64_t>(2, x));
            }
            context = neighbour_context(s, n, sum);
        }
        // w[r] still holds the previous axis's index of this rank.
        if (A) context += tables.previous[w[r] >> 16][w[r] & 0xffff];

        BitModel* unary = models.unary[context & 0xff];
        uint64_t mag = 0;
        while (mag < format::kContextEscape &&
               d.decode(unary[std::min<uint64_t>(mag, format::kContextPositions - 1)]))
            ++mag;
        count += mag + (mag < format::kContextEscape);
        if (mag == format::kContextEscape) {
            uint64_t x;
            if (!decode_escape(d, models, &x) || x >= uint64_t(kMaxQuantizationIndex)) return false;
            mag += x - 1;
            if (mag >= uint64_t(kMaxQuantizationIndex)) return false;
            count += 2 * uint64_t(63 - __builtin_clzll(x)) + 1;
        }
        int64_t v = int64_t(mag);
        if (mag) {
            uint32_t c = (context >> 8) + uint32_t(std::min<uint64_t>(mag - 1, 2));
            if (d.decode(models.sign[c])) v = -v;
            ++count;
            ++signs;
        }
        qa[r] = v;
        w[r] = uint32_t(std::min<uint64_t>(mag, 16)) +
               (uint32_t(std::max<int64_t>(-2, std::min<int64_t>(2, v)) + 2) << 16);
    }
    *symbols += count;
    *nonzero += signs;
    return true;
}

} // namespace

bool decode_context_indices(RangeDecoder& coder, int64_t* q, const MeshPredictor& m,
                            uint64_t* symbols, uint64_t* nonzero) {
    static const ContextTables tables;
    DecoderModels models;
    BitDecoder d(coder.state());
    std::unique_ptr<uint32_t[]> w(new uint32_t[size_t(m.vertex_count) + 1]);
    w[m.vertex_count] = 0;
    uint64_t count = 0, signs = 0;
    if (!decode_axis<0>(d, models, q, m, w.get(), tables, &count, &signs) ||
        !decode_axis<1>(d, models, q, m, w.get(), tables, &count, &signs) ||
        !decode_axis<2>(d, models, q, m, w.get(), tables, &count, &signs))
        return false;
    coder.set_state(d.state());
    *symbols = count;
    *nonzero = signs;
    return true;
}

} // namespace hdmc
