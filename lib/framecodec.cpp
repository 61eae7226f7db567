#include "framecodec.h"

#include <algorithm>
#include <cassert>
#include <cstring>

#include "bitstream.h"
#include "contexts.h"
#include "format.h"
#include "golomb.h"
#include "quantizer.h"

namespace hdmc {

namespace {

size_t varint_size(uint64_t v) {
    size_t n = 1;
    while (v >= 0x80) {
        v >>= 7;
        ++n;
    }
    return n;
}

// Binary symbols of one magnitude: unary (or escape) part, terminating zero, remainder.
uint64_t golomb_symbols(uint64_t magnitude, uint32_t k) {
    uint64_t n = magnitude >> k;
    if (n < format::kUnaryEscape) return n + 1 + k;
    uint64_t e = n - format::kUnaryEscape + 1;
    uint32_t len = 63 - uint32_t(__builtin_clzll(e));
    return format::kUnaryEscape + 2 * uint64_t(len) + 1 + k;
}

// What a magnitude decoder found: indices before EOF, non-zero ones, symbols read.
struct MagnitudeCounts {
    size_t decoded = 0, nonzero = 0;
    uint64_t symbols = 0;
};

// The general case: one Golomb-Rice code per index until EOF. Writes mags[0, decoded) and
// zeros after; false on a code the encoder cannot produce.
bool decode_golomb_magnitudes(RangeDecoder& rc, const GolombModels& gm, uint32_t k, uint64_t* mags,
                              size_t count, MagnitudeCounts* c) {
    size_t i = 0;
    for (; i < count; ++i) {
        uint32_t s = rc.decode(*gm.symbols);
        if (s == format::kSymbolEof) break;
        uint64_t mag;
        if (!golomb_decode(rc, gm, s, k, &mag) || mag >= uint64_t(kMaxQuantizationIndex))
            return false;
        mags[i] = mag;
        c->nonzero += mag != 0;
        c->symbols += golomb_symbols(mag, k);
    }
    if (i == count && rc.decode(*gm.symbols) != format::kSymbolEof) return false;
    c->decoded = i;
    c->symbols += 1; // EOF
    std::memset(mags + i, 0, (count - i) * sizeof(uint64_t));
    return true;
}

// k = 0, the usual case with eq. (2) read literally: every magnitude is plain unary. One loop
// over symbols with no branch on their values (only on the rare EOF and escape), because the
// end of each unary code is unpredictable and mispredictions dominated the decoder. Counting
// is left to a separate pass so the loop keeps few live values.
template <bool Rescale>
bool decode_unary_magnitudes(RangeDecoder& coder, FrequencyModel& model, uint64_t* mags,
                             size_t count, MagnitudeCounts* c) {
    // Copies whose address never escapes, so that the compiler can keep coder and model state
    // in registers.
    RangeDecoder rc = coder;
    FrequencyModel symbols = model;
    size_t i = 0;
    uint64_t n = 0;            // ones of the current code so far
    uint64_t escape_extra = 0; // symbols of escape codes beyond the plain unary count
    for (;;) {
        uint32_t s = rc.decode_binary_until_eof<Rescale>(symbols);
        if (s == format::kSymbolEof) break;
        if (i == count) return false; // EOF must follow the last index
        mags[i] = n;                  // final when s is the terminating zero
        uint64_t zero = 1 - uint64_t(s);
        i += zero;
        n = (n + 1) & (zero - 1);
        if (__builtin_expect(n == format::kUnaryEscape, 0)) {
            // Exp-Golomb excess after 64 ones: L ones, a zero, then L bits.
            uint32_t len = 0;
            for (;;) {
                s = rc.decode_as<3, Rescale>(symbols);
                if (s == format::kSymbol0) break;
                if (s == format::kSymbolEof || ++len > 61) return false;
            }
            uint64_t e = 1;
            for (uint32_t b = 0; b < len; ++b) {
                s = rc.decode_as<3, Rescale>(symbols);
                if (s == format::kSymbolEof) return false;
                e = (e << 1) | s;
            }
            uint64_t mag = format::kUnaryEscape + e - 1;
            if (mag >= uint64_t(kMaxQuantizationIndex) || i == count) return false;
            mags[i++] = mag;
            escape_extra += format::kUnaryEscape + 2 * uint64_t(len) + 1;
            escape_extra -= mag + 1; // the plain count below assumes mag + 1 symbols
            n = 0;
        }
    }
    if (n != 0) return false; // EOF inside a code
    coder = rc;
    model = symbols;
    uint64_t sum = 0, nonzero = 0;
    for (size_t j = 0; j < i; ++j) {
        sum += mags[j];
        nonzero += mags[j] != 0;
    }
    c->decoded = i;
    c->nonzero = nonzero;
    c->symbols = sum + i + escape_extra + 1; // each magnitude m is m ones and a zero; EOF
    std::memset(mags + i, 0, (count - i) * sizeof(uint64_t));
    return true;
}

} // namespace

FrameCounts encode_frame_payload(std::vector<uint8_t>& out, const int64_t* q, size_t count,
                                 const FrameCoding& coding, EntropyModels& models) {
    FrameCounts counts;
    size_t last = count; // one past the last non-zero index
    while (last > 0 && q[last - 1] == 0)
        --last;
    assert(coding.step_code <= format::kMaxStepCode && (coding.contexts || !coding.step_code));
    uint8_t kbits = coding.contexts  ? uint8_t(coding.step_code << format::kPayloadStepShift)
                    : coding.write_k ? uint8_t(coding.k << format::kPayloadKShift)
                                     : 0;
    if (last == 0) {
        out.push_back(kbits); // the one-bit all-zero frame, padded to a byte
        return counts;
    }

    size_t start = out.size();
    EntropyModels saved = models; // restored if the raw fallback wins
    out.push_back(uint8_t(format::kPayloadNonzero | kbits));

    std::vector<uint8_t> coded;
    RangeEncoder rc(coded);
    size_t nonzero = 0;
    for (size_t i = 0; i < last; ++i)
        nonzero += q[i] != 0;
    if (coding.contexts) {
        counts.symbols = encode_context_indices(rc, q, *coding.contexts);
    } else {
        GolombModels gm{&models.symbols, coding.separate_remainder ? &models.remainder : nullptr};
        for (size_t i = 0; i < last; ++i) {
            uint64_t mag = q[i] < 0 ? uint64_t(0) - uint64_t(q[i]) : uint64_t(q[i]);
            golomb_encode(rc, gm, mag, coding.k);
            counts.symbols += golomb_symbols(mag, coding.k);
        }
        counts.symbols += 1; // EOF
        rc.encode(models.symbols, format::kSymbolEof);
    }
    counts.nonzero = uint32_t(nonzero);
    rc.finish();

    size_t raw_size = 0;
    for (size_t i = 0; i < count; ++i)
        raw_size += varint_size(zigzag(q[i]));
    size_t sign_bytes = coding.contexts ? 0 : (nonzero + 7) / 8; // context coding codes signs
    size_t coded_size = varint_size(coded.size()) + coded.size() + sign_bytes;
    if (coded_size <= raw_size) {
        ByteWriter w(out);
        w.varint(coded.size());
        w.bytes(coded.data(), coded.size());
        if (!coding.contexts) {
            BitWriter signs(out);
            for (size_t i = 0; i < last; ++i)
                if (q[i]) signs.bit(q[i] < 0);
            signs.finish();
        }
    } else {
        // Only inputs far outside what the range coder is shaped for get here (the bound of
        // hdmc_encode_bound relies on it): store the indices themselves.
        models = saved;
        out[start] |= format::kPayloadRaw;
        ByteWriter w(out);
        for (size_t i = 0; i < count; ++i)
            w.varint(zigzag(q[i]));
        counts.symbols = 0;
    }
    return counts;
}

hdmc_result decode_frame_payload(int64_t* q, size_t count, const uint8_t* payload, size_t size,
                                 const FrameCoding& coding, EntropyModels& models, uint32_t* k_out,
                                 FrameCounts* counts) {
    if (size < 1) return HDMC_ERROR_CORRUPT;
    uint8_t flags = payload[0];
    uint32_t k = coding.k;
    *counts = FrameCounts();
    if (coding.contexts) {
        counts->step_code = flags >> format::kPayloadStepShift; // every 6-bit value is valid
    } else if (coding.write_k) {
        k = flags >> format::kPayloadKShift;
        if (k > format::kMaxGolombK) return HDMC_ERROR_CORRUPT;
    } else if (flags >> format::kPayloadKShift) {
        return HDMC_ERROR_CORRUPT;
    }
    if (k_out) *k_out = k;

    if (!(flags & format::kPayloadNonzero)) {
        if ((flags & format::kPayloadRaw) || size != 1) return HDMC_ERROR_CORRUPT;
        std::memset(q, 0, count * sizeof(int64_t));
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
    // Local copies, written back at the end, keep the models out of memory in the loop.
    FrequencyModel symbols = models.symbols, remainder = models.remainder;
    GolombModels gm{&symbols, coding.separate_remainder ? &remainder : nullptr};
    uint64_t* mags = reinterpret_cast<uint64_t*>(q); // magnitudes first, signs applied below
    MagnitudeCounts mc;
    if (coding.contexts) {
        uint64_t nonzero = 0;
        if (!decode_context_indices(rc, q, *coding.contexts, &counts->symbols, &nonzero))
            return HDMC_ERROR_CORRUPT;
        // The flags byte said some index is non-zero; the body ends the payload.
        if (!nonzero || !rc.consistent() || r.remaining()) return HDMC_ERROR_CORRUPT;
        counts->nonzero = uint32_t(nonzero);
        return HDMC_OK;
    } else {
        bool ok = k != 0            ? decode_golomb_magnitudes(rc, gm, k, mags, count, &mc)
                  : symbols.rescale ? decode_unary_magnitudes<true>(rc, symbols, mags, count, &mc)
                                    : decode_unary_magnitudes<false>(rc, symbols, mags, count, &mc);
        if (!ok) return HDMC_ERROR_CORRUPT;
        models.symbols = symbols;
        models.remainder = remainder;
        // The encoder puts EOF right after the last non-zero index; anything else is not ours.
        if (mc.decoded == 0 || mags[mc.decoded - 1] == 0 || !rc.consistent())
            return HDMC_ERROR_CORRUPT;
    }
    const size_t last = mc.decoded;

    size_t sign_bytes = (mc.nonzero + 7) / 8;
    if (r.remaining() != sign_bytes) return HDMC_ERROR_CORRUPT;
    const uint8_t* signs = r.skip(sign_bytes);
    // Branch-free: whether an index is zero is as unpredictable as the symbols were. A zero
    // index reads (and ignores) the next sign bit, clamped to the last byte.
    size_t bit = 0;
    for (size_t i = 0; i < last; ++i) {
        uint64_t m = mags[i];
        uint64_t nz = m != 0;
        size_t byte = std::min(bit >> 3, sign_bytes - 1);
        uint64_t negative = (signs[byte] >> (7 - (bit & 7))) & nz;
        q[i] = int64_t((m ^ (0 - negative)) + negative);
        bit += nz;
    }
    counts->nonzero = uint32_t(mc.nonzero);
    counts->symbols = mc.symbols;
    return HDMC_OK;
}

} // namespace hdmc
