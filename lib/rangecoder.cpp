#include "rangecoder.h"

#include <vector>

namespace hdmc {

namespace {
const uint64_t* make_reciprocals() {
    static std::vector<uint64_t> table(kReciprocalTableSize);
    table[0] = 0; // unused: totals are >= 2
    for (uint64_t t = 1; t < kReciprocalTableSize; ++t)
        table[t] = ~uint64_t(0) / t;
    return table.data();
}
} // namespace

const uint64_t* const kReciprocals = make_reciprocals();

void RangeEncoder::shift_low() {
    // low < 0xff << 48: the top byte can no longer receive a carry; low >= 2^56: a carry came.
    if (low_ < (uint64_t(0xff) << 48) || low_ > kMask) {
        uint8_t carry = uint8_t(low_ >> 56);
        if (!first_) out_.push_back(uint8_t(cache_ + carry));
        first_ = false;
        for (; pending_; --pending_)
            out_.push_back(uint8_t(0xff + carry));
        cache_ = uint8_t(low_ >> 48);
    } else {
        ++pending_;
    }
    low_ = (low_ << 8) & kMask;
}

void RangeEncoder::finish() {
    // Any value in [low, low + range) identifies the stream; take the one with the most trailing
    // zero bits so that the dropped tail is as long as possible.
    for (int shift = 55; shift >= 0; --shift) {
        uint64_t unit = uint64_t(1) << shift;
        uint64_t v = (low_ + unit - 1) & ~(unit - 1);
        if (v >= low_ && v - low_ < range_) {
            low_ = v;
            break;
        }
    }
    for (int i = 0; i < 8; ++i)
        shift_low();
    while (out_.size() > start_ && out_.back() == 0)
        out_.pop_back();
}

} // namespace hdmc
