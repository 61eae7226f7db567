// Adaptive range coder over small alphabets (paper section 2.4: {0, 1, EOF}).
//
// A carry-propagating range coder in the style of Schindler/LZMA, widened to a 56-bit range so
// that totals up to 2^32 keep full precision: the HMOCC baseline never rescales its counts and
// over a long sequence they pass 2^16 by far. The last symbol of an alphabet takes the rounding
// excess of the range, so the decoder needs one division per symbol and no search.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hdmc {

// Symbol counts of one adaptive model. Counts start uniform (all 1) and grow by one per coded
// symbol; with rescaling (the paper's rule) a count reaching 2^16-1 halves the counts of
// symbols 0 and 1, rounded down but kept >= 1 so that no symbol becomes uncodable, and leaves
// the EOF count alone.
struct FrequencyModel {
    uint64_t count[3];
    uint64_t total;
    uint32_t symbols; // 2 or 3
    bool rescale;

    FrequencyModel(uint32_t symbol_count = 3, bool rescale_counts = true) {
        symbols = symbol_count;
        rescale = rescale_counts;
        reset();
    }
    void reset() {
        count[0] = count[1] = count[2] = 1;
        total = symbols;
        if (symbols == 2) count[2] = 0;
    }
    void update(uint32_t s) {
        ++count[s];
        ++total;
        if (rescale && count[s] >= 0xffff) {
            count[0] = count[0] / 2 ? count[0] / 2 : 1;
            count[1] = count[1] / 2 ? count[1] / 2 : 1;
            total = count[0] + count[1] + count[2];
        }
    }
};

class RangeEncoder {
public:
    explicit RangeEncoder(std::vector<uint8_t>& out) : out_(out) {}

    void encode(FrequencyModel& m, uint32_t s) {
        uint64_t r = range_ / m.total;
        uint64_t cum = s == 0 ? 0 : (s == 1 ? m.count[0] : m.count[0] + m.count[1]);
        low_ += r * cum;
        range_ = s + 1 == m.symbols ? range_ - r * cum : r * m.count[s];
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
    RangeDecoder(const uint8_t* data, size_t size) : data_(data), size_(size) {
        for (int i = 0; i < 7; ++i) code_ = (code_ << 8) | next_byte();
    }

    uint32_t decode(FrequencyModel& m) {
        uint64_t r = range_ / m.total;
        uint64_t c0 = r * m.count[0];
        uint32_t s;
        uint64_t cum;
        if (code_ < c0) {
            s = 0;
            cum = 0;
        } else if (m.symbols == 2 || code_ < c0 + r * m.count[1]) {
            s = 1;
            cum = c0;
        } else {
            s = 2;
            cum = c0 + r * m.count[1];
        }
        code_ -= cum;
        range_ = s + 1 == m.symbols ? range_ - cum : r * m.count[s];
        while (range_ < kBottom) {
            range_ <<= 8;
            code_ = ((code_ << 8) | next_byte()) & kMask;
        }
        m.update(s);
        return s;
    }

    // A valid stream leaves code < range; anything else means the bytes were not produced by
    // the encoder (a decoder symptom of corruption; cheap to check once per block).
    bool consistent() const { return code_ < range_; }

private:
    static constexpr uint64_t kBottom = uint64_t(1) << 48;
    static constexpr uint64_t kMask = (uint64_t(1) << 56) - 1;
    uint32_t next_byte() {
        uint32_t b = pos_ < size_ ? data_[pos_] : 0;
        ++pos_;
        return b;
    }

    const uint8_t* data_;
    size_t size_;
    size_t pos_ = 0;
    uint64_t code_ = 0;
    uint64_t range_ = kMask;
};

} // namespace hdmc
