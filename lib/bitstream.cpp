#include "bitstream.h"

#include <cstring>

namespace hdmc {

namespace {
// Slicing-by-8 tables: eight bytes per step instead of one; the decoder checks every packet.
struct CrcTables {
    uint32_t t[8][256];
    CrcTables() {
        for (uint32_t i = 0; i < 256; ++i) {
            uint32_t c = i;
            for (int k = 0; k < 8; ++k)
                c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
            t[0][i] = c;
        }
        for (uint32_t i = 0; i < 256; ++i)
            for (int j = 1; j < 8; ++j)
                t[j][i] = t[0][t[j - 1][i] & 0xff] ^ (t[j - 1][i] >> 8);
    }
};
const CrcTables kCrc;
} // namespace

// CRC-32 as in zlib/PNG (reflected polynomial 0xEDB88320), so any zlib can check a packet.
uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc) {
    crc = ~crc;
    const auto& t = kCrc.t;
    for (; size >= 8; size -= 8, data += 8) {
        uint32_t lo = crc ^ (uint32_t(data[0]) | uint32_t(data[1]) << 8 | uint32_t(data[2]) << 16 |
                             uint32_t(data[3]) << 24);
        uint32_t hi = uint32_t(data[4]) | uint32_t(data[5]) << 8 | uint32_t(data[6]) << 16 |
                      uint32_t(data[7]) << 24;
        crc = t[7][lo & 0xff] ^ t[6][(lo >> 8) & 0xff] ^ t[5][(lo >> 16) & 0xff] ^ t[4][lo >> 24] ^
              t[3][hi & 0xff] ^ t[2][(hi >> 8) & 0xff] ^ t[1][(hi >> 16) & 0xff] ^ t[0][hi >> 24];
    }
    for (size_t i = 0; i < size; ++i)
        crc = t[0][(crc ^ data[i]) & 0xff] ^ (crc >> 8);
    return ~crc;
}

void ByteWriter::u32(uint32_t v) {
    for (int i = 0; i < 4; ++i)
        out_.push_back(uint8_t(v >> (8 * i)));
}

void ByteWriter::f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    for (int i = 0; i < 8; ++i)
        out_.push_back(uint8_t(bits >> (8 * i)));
}

void ByteWriter::varint(uint64_t v) {
    while (v >= 0x80) {
        out_.push_back(uint8_t(v | 0x80));
        v >>= 7;
    }
    out_.push_back(uint8_t(v));
}

uint32_t ByteReader::u8() {
    if (pos_ + 1 > size_) {
        failed_ = true;
        pos_ = size_;
        return 0;
    }
    return data_[pos_++];
}

uint32_t ByteReader::u32() {
    if (size_ - pos_ < 4) {
        failed_ = true;
        pos_ = size_;
        return 0;
    }
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
        v |= uint32_t(data_[pos_ + i]) << (8 * i);
    pos_ += 4;
    return v;
}

double ByteReader::f64() {
    if (size_ - pos_ < 8) {
        failed_ = true;
        pos_ = size_;
        return 0;
    }
    uint64_t bits = 0;
    for (int i = 0; i < 8; ++i)
        bits |= uint64_t(data_[pos_ + i]) << (8 * i);
    pos_ += 8;
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
}

uint64_t ByteReader::varint() {
    uint64_t v = 0;
    for (unsigned shift = 0; shift < 70; shift += 7) {
        if (pos_ >= size_) {
            failed_ = true;
            return 0;
        }
        uint8_t byte = data_[pos_++];
        if (shift == 63 && byte > 1) break; // would overflow 64 bits
        v |= uint64_t(byte & 0x7f) << shift;
        if (!(byte & 0x80)) return v;
    }
    overlong_ = true;
    return 0;
}

const uint8_t* ByteReader::skip(size_t size) {
    if (size_ - pos_ < size) {
        failed_ = true;
        pos_ = size_;
        return nullptr;
    }
    const uint8_t* p = data_ + pos_;
    pos_ += size;
    return p;
}

} // namespace hdmc
