// Byte- and bit-level I/O for the container: little-endian integers, LEB128 varints, CRC-32,
// and MSB-first raw bit packing (written here; the frame decoder reads sign bits directly). Readers
// are bounds-checked: they never read past their end and remember the first failure instead of
// aborting, so decoders check once per block.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hdmc {

// Signed <-> unsigned with small magnitudes kept small: 0, -1, 1, -2, ... -> 0, 1, 2, 3, ...
inline uint64_t zigzag(int64_t v) {
    return (uint64_t(v) << 1) ^ uint64_t(v >> 63);
}
inline int64_t unzigzag(uint64_t u) {
    return int64_t(u >> 1) ^ -int64_t(u & 1);
}

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);

class ByteWriter {
  public:
    explicit ByteWriter(std::vector<uint8_t>& out) : out_(out) {}
    void u8(uint32_t v) { out_.push_back(uint8_t(v)); }
    void u32(uint32_t v);
    void f64(double v);
    void varint(uint64_t v);
    void bytes(const uint8_t* data, size_t size) { out_.insert(out_.end(), data, data + size); }
    size_t size() const { return out_.size(); }

  private:
    std::vector<uint8_t>& out_;
};

class ByteReader {
  public:
    ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
    uint32_t u8();
    uint32_t u32();
    double f64();
    // Unsigned LEB128 of at most 10 bytes; longer or overflowing encodings fail.
    uint64_t varint();
    // Returns a pointer to the next size bytes and skips them, or nullptr when too few remain.
    const uint8_t* skip(size_t size);
    size_t position() const { return pos_; }
    size_t remaining() const { return size_ - pos_; }
    bool failed() const { return failed_; }
    bool overlong() const { return overlong_; }

  private:
    const uint8_t* data_;
    size_t size_;
    size_t pos_ = 0;
    bool failed_ = false;   // ran past the end
    bool overlong_ = false; // a varint was malformed
};

// Raw bits, most significant first; the last byte is padded with zeros.
class BitWriter {
  public:
    explicit BitWriter(std::vector<uint8_t>& out) : out_(out) {}
    void bit(uint32_t b) {
        acc_ = (acc_ << 1) | (b & 1);
        if (++count_ == 8) flush_byte();
    }
    void finish() {
        if (count_) {
            acc_ <<= 8 - count_;
            flush_byte();
        }
    }

  private:
    void flush_byte() {
        out_.push_back(uint8_t(acc_));
        acc_ = 0;
        count_ = 0;
    }
    std::vector<uint8_t>& out_;
    uint32_t acc_ = 0;
    unsigned count_ = 0;
};

} // namespace hdmc
