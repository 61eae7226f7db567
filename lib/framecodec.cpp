#include "framecodec.h"

#include <cstring>

#include "bitstream.h"
#include "format.h"
#include "golomb.h"
#include "quantizer.h"

namespace hdmc {

namespace {

uint64_t zigzag(int64_t v) { return (uint64_t(v) << 1) ^ uint64_t(v >> 63); }
int64_t unzigzag(uint64_t u) { return int64_t(u >> 1) ^ -int64_t(u & 1); }

size_t varint_size(uint64_t v) {
    size_t n = 1;
    while (v >= 0x80) {
        v >>= 7;
        ++n;
    }
    return n;
}

} // namespace

// Binary symbols of one magnitude: unary (or escape) part, terminating zero, remainder.
uint64_t golomb_symbols(uint64_t magnitude, uint32_t k) {
    uint64_t n = magnitude >> k;
    if (n < format::kUnaryEscape) return n + 1 + k;
    uint64_t e = n - format::kUnaryEscape + 1;
    uint32_t len = 63 - uint32_t(__builtin_clzll(e));
    return format::kUnaryEscape + 2 * uint64_t(len) + 1 + k;
}

FrameCounts encode_frame_payload(std::vector<uint8_t>& out, const int64_t* q, size_t count,
                                 const FrameCoding& coding, EntropyModels& models) {
    FrameCounts counts;
    size_t last = count; // one past the last non-zero index
    while (last > 0 && q[last - 1] == 0) --last;
    uint8_t kbits = coding.write_k ? uint8_t(coding.k << format::kPayloadKShift) : 0;
    if (last == 0) {
        out.push_back(kbits); // the one-bit all-zero frame, padded to a byte
        return counts;
    }

    size_t start = out.size();
    EntropyModels saved = models; // restored if the raw fallback wins
    out.push_back(uint8_t(format::kPayloadNonzero | kbits));

    std::vector<uint8_t> coded;
    RangeEncoder rc(coded);
    GolombModels gm{&models.symbols, coding.separate_remainder ? &models.remainder : nullptr};
    size_t nonzero = 0;
    for (size_t i = 0; i < last; ++i) {
        uint64_t mag = q[i] < 0 ? uint64_t(0) - uint64_t(q[i]) : uint64_t(q[i]);
        golomb_encode(rc, gm, mag, coding.k);
        nonzero += mag != 0;
        counts.symbols += golomb_symbols(mag, coding.k);
    }
    counts.symbols += 1; // EOF
    counts.nonzero = uint32_t(nonzero);
    rc.encode(models.symbols, format::kSymbolEof);
    rc.finish();

    size_t raw_size = 0;
    for (size_t i = 0; i < count; ++i) raw_size += varint_size(zigzag(q[i]));
    size_t coded_size = varint_size(coded.size()) + coded.size() + (nonzero + 7) / 8;
    if (coded_size <= raw_size) {
        ByteWriter w(out);
        w.varint(coded.size());
        w.bytes(coded.data(), coded.size());
        BitWriter signs(out);
        for (size_t i = 0; i < last; ++i)
            if (q[i]) signs.bit(q[i] < 0);
        signs.finish();
    } else {
        // Only inputs far outside what the range coder is shaped for get here (the bound of
        // hdmc_encode_bound relies on it): store the indices themselves.
        models = saved;
        out[start] |= format::kPayloadRaw;
        ByteWriter w(out);
        for (size_t i = 0; i < count; ++i) w.varint(zigzag(q[i]));
        counts.symbols = 0;
    }
    return counts;
}

hdmc_result decode_frame_payload(int64_t* q, size_t count, const uint8_t* payload, size_t size,
                                 const FrameCoding& coding, EntropyModels& models,
                                 uint32_t* k_out, FrameCounts* counts) {
    if (size < 1) return HDMC_ERROR_CORRUPT;
    uint8_t flags = payload[0];
    uint32_t k = coding.k;
    if (coding.write_k) {
        k = flags >> format::kPayloadKShift;
        if (k > format::kMaxGolombK) return HDMC_ERROR_CORRUPT;
    } else if (flags >> format::kPayloadKShift) {
        return HDMC_ERROR_CORRUPT;
    }
    if (k_out) *k_out = k;
    std::memset(q, 0, count * sizeof(int64_t));
    *counts = FrameCounts();

    if (!(flags & format::kPayloadNonzero)) {
        if ((flags & format::kPayloadRaw) || size != 1) return HDMC_ERROR_CORRUPT;
        return HDMC_OK;
    }

    ByteReader r(payload + 1, size - 1);
    if (flags & format::kPayloadRaw) {
        size_t nonzero = 0;
        for (size_t i = 0; i < count; ++i) {
            uint64_t u = r.varint();
            if (u >= (uint64_t(1) << 63)) return HDMC_ERROR_CORRUPT; // |q| >= 2^62
            q[i] = unzigzag(u);
            nonzero += q[i] != 0;
        }
        if (r.failed() || r.overlong() || r.remaining() || !nonzero) return HDMC_ERROR_CORRUPT;
        counts->nonzero = uint32_t(nonzero);
        return HDMC_OK;
    }

    uint64_t coded_size = r.varint();
    if (r.failed() || r.overlong() || coded_size > r.remaining()) return HDMC_ERROR_CORRUPT;
    const uint8_t* coded = r.skip(size_t(coded_size));
    RangeDecoder rc(coded, size_t(coded_size));
    GolombModels gm{&models.symbols, coding.separate_remainder ? &models.remainder : nullptr};
    size_t nonzero = 0, last = 0, eof_at = count;
    uint64_t* mags = reinterpret_cast<uint64_t*>(q); // magnitudes first, signs applied below
    for (size_t i = 0; i < count; ++i) {
        uint32_t s = rc.decode(models.symbols);
        if (s == format::kSymbolEof) {
            eof_at = i;
            break;
        }
        uint64_t mag;
        if (!golomb_decode(rc, gm, s, k, &mag) || mag >= uint64_t(kMaxQuantizationIndex))
            return HDMC_ERROR_CORRUPT;
        mags[i] = mag;
        counts->symbols += golomb_symbols(mag, k);
        if (mag) {
            ++nonzero;
            last = i + 1;
        }
    }
    if (eof_at == count && rc.decode(models.symbols) != format::kSymbolEof)
        return HDMC_ERROR_CORRUPT;
    // The encoder puts EOF right after the last non-zero index; anything else is not ours.
    if (!nonzero || last != eof_at || !rc.consistent()) return HDMC_ERROR_CORRUPT;

    size_t sign_bytes = (nonzero + 7) / 8;
    if (r.remaining() != sign_bytes) return HDMC_ERROR_CORRUPT;
    BitReader signs(r.skip(sign_bytes), sign_bytes);
    for (size_t i = 0; i < last; ++i) {
        if (!mags[i]) continue;
        int64_t m = int64_t(mags[i]);
        q[i] = signs.bit() ? -m : m;
    }
    counts->nonzero = uint32_t(nonzero);
    counts->symbols += 1; // EOF
    return HDMC_OK;
}

} // namespace hdmc
