#include "connectivity.h"

#include "bitstream.h"
#include "rangecoder.h"

namespace hdmc {

namespace {

constexpr uint8_t kMethodRangeCoded = 0;
constexpr uint8_t kMethodRaw = 1;
constexpr uint32_t kMaxPrefix = 33; // zigzag of a 32-bit delta plus one needs at most 33 bits

struct Models {
    FrequencyModel prefix[kMaxPrefix + 1];
    FrequencyModel suffix[kMaxPrefix];
    Models() {
        for (auto& m : prefix)
            m = FrequencyModel(2);
        for (auto& m : suffix)
            m = FrequencyModel(2);
    }
};

uint64_t delta_code(uint32_t value, uint32_t previous) {
    int64_t d = int64_t(value) - int64_t(previous);
    return ((uint64_t(d) << 1) ^ uint64_t(d >> 63)) + 1; // zigzag, plus one for Exp-Golomb
}

} // namespace

size_t connectivity_bound(size_t index_count) {
    return 1 + 5 * index_count;
}

void encode_connectivity(std::vector<uint8_t>& out, const uint32_t* indices, size_t index_count) {
    size_t start = out.size();
    out.push_back(kMethodRangeCoded);
    {
        Models m;
        RangeEncoder rc(out);
        uint32_t previous = 0;
        for (size_t i = 0; i < index_count; ++i) {
            uint64_t e = delta_code(indices[i], previous);
            uint32_t len = 63 - uint32_t(__builtin_clzll(e));
            for (uint32_t b = 0; b < len; ++b)
                rc.encode(m.prefix[b], 1);
            rc.encode(m.prefix[len], 0);
            for (uint32_t b = len; b-- > 0;)
                rc.encode(m.suffix[b], uint32_t(e >> b) & 1);
            previous = indices[i];
        }
        rc.finish();
    }
    // Raw little-endian indices when modelling does not pay (tiny or random meshes); this is
    // also what makes connectivity_bound hold.
    if (out.size() - start > 1 + 4 * index_count) {
        out.resize(start);
        ByteWriter w(out);
        w.u8(kMethodRaw);
        for (size_t i = 0; i < index_count; ++i)
            w.u32(indices[i]);
    }
}

hdmc_result decode_connectivity(uint32_t* indices, size_t index_count, uint32_t vertex_count,
                                const uint8_t* payload, size_t size) {
    if (size < 1) return HDMC_ERROR_CORRUPT;
    if (payload[0] == kMethodRaw) {
        if (size != 1 + 4 * index_count) return HDMC_ERROR_CORRUPT;
        ByteReader r(payload + 1, size - 1);
        for (size_t i = 0; i < index_count; ++i) {
            indices[i] = r.u32();
            if (indices[i] >= vertex_count) return HDMC_ERROR_CORRUPT;
        }
        return HDMC_OK;
    }
    if (payload[0] != kMethodRangeCoded) return HDMC_ERROR_CORRUPT;
    Models m;
    RangeDecoder rc(payload + 1, size - 1);
    uint32_t previous = 0;
    for (size_t i = 0; i < index_count; ++i) {
        uint32_t len = 0;
        while (rc.decode(m.prefix[len]) == 1)
            if (++len > kMaxPrefix - 1) return HDMC_ERROR_CORRUPT;
        uint64_t e = 1;
        for (uint32_t b = len; b-- > 0;)
            e = (e << 1) | rc.decode(m.suffix[b]);
        uint64_t z = e - 1;
        int64_t d = int64_t(z >> 1) ^ -int64_t(z & 1);
        int64_t v = int64_t(previous) + d;
        if (v < 0 || v >= int64_t(vertex_count)) return HDMC_ERROR_CORRUPT;
        indices[i] = uint32_t(v);
        previous = indices[i];
    }
    if (!rc.consistent()) return HDMC_ERROR_CORRUPT;
    return HDMC_OK;
}

} // namespace hdmc
