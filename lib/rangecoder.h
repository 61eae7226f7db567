// Adaptive range coder over small alphabets (paper section 2.4: {0, 1, EOF}).
//
// A carry-propagating range coder in the style of Schindler/LZMA, widened to a 56-bit range so
// that totals up to 2^32 keep full precision: the HMOCC baseline never rescales its counts and
// over a long sequence they pass 2^16 by far. The last symbol of an alphabet takes the rounding
// excess of the range, so the decoder needs no search.
//
// The range is split with r = mulhi(range, floor((2^64 - 1) / total)) rather than
// range / total: the reciprocal depends only on the model, so it comes from a table (totals of
// rescaled models stay below 2^17) and the division leaves the symbol-to-symbol dependency
// chain. r <= range / total still holds, which is all the coder needs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hdmc {

constexpr uint64_t kReciprocalTableSize = uint64_t(1) << 18;
extern const uint64_t* const kReciprocals; // kReciprocals[t] = floor((2^64 - 1) / t), t >= 1

inline uint64_t reciprocal(uint64_t total) {
    return total < kReciprocalTableSize ? kReciprocals[total] : ~uint64_t(0) / total;
}

inline uint64_t split_range(uint64_t range, uint64_t total) {
    return uint64_t((unsigned __int128)range * reciprocal(total) >> 64);
}

// Symbol counts of one adaptive model. Counts start uniform (all 1) and grow by one per coded
// symbol; with rescaling (the paper's rule) a count reaching 2^16-1 halves the counts of
// symbols 0 and 1, rounded down but kept >= 1 so that no symbol becomes uncodable, and leaves
// the EOF count alone. Counts are separate scalars, not an array, so that a model copied into a
// local variable lives in registers through the hot loop.
struct FrequencyModel {
    uint64_t c0, c1, c2; // counts of 0, 1, EOF (c2 = 0 in a binary model)
    uint64_t total;
    uint32_t symbols; // 2 or 3
    bool rescale;

    FrequencyModel(uint32_t symbol_count = 3, bool rescale_counts = true) {
        symbols = symbol_count;
        rescale = rescale_counts;
        reset();
    }
    void reset() {
        c0 = c1 = 1;
        c2 = symbols == 3 ? 1 : 0;
        total = symbols;
    }
    uint64_t count(uint32_t s) const { return s == 0 ? c0 : (s == 1 ? c1 : c2); }
    void update(uint32_t s) { rescale ? update_as<true>(s) : update_as<false>(s); }
    // With the rescaling rule fixed at compile time, for the hot loops.
    template <bool Rescale> void update_as(uint32_t s) {
        c0 += s == 0;
        c1 += s == 1;
        c2 += s == 2;
        ++total;
        if (Rescale && (c0 >= 0xffff || c1 >= 0xffff || c2 >= 0xffff)) {
            c0 = c0 / 2 ? c0 / 2 : 1;
            c1 = c1 / 2 ? c1 / 2 : 1;
            total = c0 + c1 + c2;
        }
    }
};

class RangeEncoder {
  public:
    explicit RangeEncoder(std::vector<uint8_t>& out) : out_(out) {}

    void encode(FrequencyModel& m, uint32_t s) {
        uint64_t r = split_range(range_, m.total);
        uint64_t cum = s == 0 ? 0 : (s == 1 ? m.c0 : m.c0 + m.c1);
        low_ += r * cum;
        range_ = s + 1 == m.symbols ? range_ - r * cum : r * m.count(s);
        while (range_ < kBottom) {
            range_ <<= 8;
            shift_low();
        }
        m.update(s);
    }

    // Flushes with the shortest tail: trailing zero bytes are dropped because the decoder
    // reads zeros past the end.
    void finish();

  private:
    static constexpr uint64_t kBottom = uint64_t(1) << 48;
    static constexpr uint64_t kMask = (uint64_t(1) << 56) - 1;
    void shift_low();

    std::vector<uint8_t>& out_;
    size_t start_ = out_.size();
    uint64_t low_ = 0;
    uint64_t range_ = kMask;
    uint64_t pending_ = 0; // bytes of 0xff waiting for a possible carry
    uint8_t cache_ = 0;
    bool first_ = true; // the first cache byte is always 0 and is not written
};

class RangeDecoder {
  public:
    RangeDecoder(const uint8_t* data, size_t size) : next_(data), end_(data + size) {
        for (int i = 0; i < 7; ++i)
            code_ = (code_ << 8) | next_byte();
    }

    uint32_t decode(FrequencyModel& m) {
        if (m.symbols == 3) return m.rescale ? decode_as<3, true>(m) : decode_as<3, false>(m);
        return m.rescale ? decode_as<2, true>(m) : decode_as<2, false>(m);
    }

    // decode() with the alphabet size and rescaling fixed at compile time, for the hot loops.
    template <uint32_t Symbols, bool Rescale> uint32_t decode_as(FrequencyModel& m) {
        uint64_t r = split_range(range_, m.total);
        // Branch-free choice: the symbols of a frame are close to random, so a branch on them
        // would mispredict every few symbols.
        uint64_t b0 = r * m.c0;
        uint64_t b1 = b0 + r * m.c1;
        uint32_t ge0 = code_ >= b0;
        uint32_t ge1 = Symbols == 3 && code_ >= b1;
        uint32_t s = ge0 + ge1;
        uint64_t cum = ge1 ? b1 : (ge0 ? b0 : 0);
        uint64_t top = s + 1 == Symbols ? range_ : (ge0 ? b1 : b0);
        code_ -= cum;
        range_ = top - cum;
        normalize();
        m.update_as<Rescale>(s);
        return s;
    }

    // decode_as<3, Rescale> for a stream of 0/1 symbols where EOF comes once at the end: the
    // EOF test is a branch (predicted not taken), the 0/1 choice is branch-free, and fewer live
    // values keep the coder state in registers.
    template <bool Rescale> uint32_t decode_binary_until_eof(FrequencyModel& m) {
        uint64_t r = split_range(range_, m.total);
        uint64_t b0 = r * m.c0;
        uint64_t b1 = b0 + r * m.c1;
        if (__builtin_expect(code_ >= b1, 0)) {
            code_ -= b1;
            range_ -= b1;
            normalize();
            m.update_as<Rescale>(2);
            return 2;
        }
        uint64_t one = code_ >= b0;
        uint64_t cum = one ? b0 : 0;
        range_ = (one ? b1 : b0) - cum;
        code_ -= cum;
        normalize();
        m.c0 += one ^ 1;
        m.c1 += one;
        ++m.total;
        if (Rescale && (m.c0 >= 0xffff || m.c1 >= 0xffff)) {
            m.c0 = m.c0 / 2 ? m.c0 / 2 : 1;
            m.c1 = m.c1 / 2 ? m.c1 / 2 : 1;
            m.total = m.c0 + m.c1 + m.c2;
        }
        return uint32_t(one);
    }

    // A valid stream leaves code < range; anything else means the bytes were not produced by
    // the encoder (a decoder symptom of corruption; cheap to check once per block).
    bool consistent() const { return code_ < range_; }

    // The coder state, for a decoding loop with its own binary models that keeps the state in
    // registers (lib/contexts.cpp); it must follow normalize() to the letter.
    struct State {
        const uint8_t* next;
        const uint8_t* end;
        uint64_t code, range;
    };
    State state() const { return {next_, end_, code_, range_}; }
    void set_state(const State& s) {
        next_ = s.next;
        end_ = s.end;
        code_ = s.code;
        range_ = s.range;
    }

  private:
    static constexpr uint64_t kBottom = uint64_t(1) << 48;
    static constexpr uint64_t kMask = (uint64_t(1) << 56) - 1;
    uint32_t next_byte() {
        // Past the end reads zeros (the encoder drops trailing zero bytes); next_ stops there.
        if (next_ == end_) return 0;
        return *next_++;
    }
    void normalize() {
        while (range_ < kBottom) {
            range_ <<= 8;
            code_ = ((code_ << 8) | next_byte()) & kMask;
        }
    }

    const uint8_t* next_;
    const uint8_t* end_;
    uint64_t code_ = 0;
    uint64_t range_ = kMask;
};

} // namespace hdmc
