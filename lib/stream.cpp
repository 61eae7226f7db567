// The stream container: header, connectivity block and per-frame packets (docs/FORMAT.md),
// the closed-loop encoder over whole sequences, and the streaming decoder.
//
// Encoder and decoder reconstruct a frame with the same function (reconstruct_frame) and turn it
// into positions with the same function (output_frame), which is what makes the encoder's
// reconstruction and the decoder's output bit-identical.

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <memory>
#include <new>
#include <vector>

#include "bitstream.h"
#include "conceal.h"
#include "connectivity.h"
#include "dct.h"
#include "format.h"
#include "framecodec.h"
#include "golomb.h"
#include "hdmc.h"
#include "meshpredict.h"
#include "predict.h"
#include "quantizer.h"
#include "reorder.h"

// Part of the reference chain every decoder must reproduce bit for bit (docs/FORMAT.md 5.2,
// 5.5): each product and sum is rounded on its own. The build passes -ffp-contract=off; this
// pragma keeps Clang from fusing multiply-adds even without it (GCC has no such pragma, hence
// the flag). tests/test_determinism.cpp fails if they are fused.
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

namespace hdmc {
namespace {

// Packet type byte: frame type in the low nibble, reference count in bits 4..5.
constexpr uint8_t kPacketTypeMask = 0x0f;
constexpr unsigned kPacketRefShift = 4;
constexpr size_t kMaxPacketHeader = 1 + 5 + 2 * 5 + 5; // type, index, references, length
constexpr size_t kMaxVarint64 = 10;
// The smallest packet (docs/FORMAT.md 4): an I frame's type byte, a one-byte index varint and
// size varint, the payload's flags byte (5.4: it is never empty) and the CRC.
constexpr size_t kMinPacketBytes = 1 + 1 + 1 + 1 + 4;
// A concealing decoder cannot bound F by the bytes (lost packets cost none); this floor keeps
// short damaged streams of a few thousand frames decodable.
constexpr size_t kConcealFrameFloor = 4096;
// Decoded frames held across decode calls (the rest are dropped); live references are bounded
// by HDMC_DECODER_MAX_LIVE below it, so a held slot is always free for the frame being decoded.
constexpr size_t kMaxHeld = 8;
constexpr size_t kMaxSpare = 2;
static_assert(HDMC_DECODER_MAX_LIVE + 2 <= kMaxHeld, "a live set must leave room in held");

bool structure_valid(int s) {
    return s >= HDMC_STRUCTURE_IPP && s <= HDMC_STRUCTURE_BASE;
}

uint8_t header_flags(hdmc_predictor predictor, hdmc_k_source k_source, hdmc_bipred bipred,
                     int separate_remainder) {
    uint8_t f = 0;
    if (predictor == HDMC_PREDICTOR_FIRST_ORDER) f |= format::kFlagFirstOrderPredictor;
    if (k_source == HDMC_K_FROM_VALUES) f |= format::kFlagKFromValues;
    if (bipred == HDMC_BIPRED_DISTANCE) f |= format::kFlagBipredDistance;
    if (separate_remainder) f |= format::kFlagSeparateRemainderModel;
    return f;
}

// HMOCC keeps the MoCap codec's statistics: carried across frames, never rescaled.
bool carries_models(hdmc_structure s) {
    return s == HDMC_STRUCTURE_HMOCC;
}

// The working buffers of one frame's transform and reconstruction.
struct FrameWork {
    std::unique_ptr<DctPlan> dct; // paper mode only: a plan costs milliseconds and megabytes
    std::vector<double> a, b;     // scratch
    std::vector<int64_t> q;
    MeshPredictor mesh; // mode 1 (best): used instead of the DCT when active
    // Paper mode from version 4: reconstructions (and so predictions) are DCT coefficients.
    bool coefficients = false;
    FrameWork(size_t n, bool transform)
        : dct(transform ? new DctPlan(n) : nullptr), a(n), b(n), q(n) {}
};

hdmc_reconstruction_domain domain_of(uint32_t version, uint32_t mode) {
    return mode == format::kModePaper && version >= format::kVersion4 ? HDMC_DOMAIN_COEFFICIENTS
                                                                      : HDMC_DOMAIN_POSITIONS;
}

// recon = prediction + IDCT(q * step) (paper, versions 1-3), prediction + q * step (paper,
// version 4: both in the coefficient domain) or prediction + the neighbour-predicted residual
// (best): the one reconstruction shared by encoder and decoder. Version 4 keeps the IDCT out of
// the reference chain, so the chain is a fixed sequence of binary64 operations that another
// decoder with another (correct) IDCT reproduces bit for bit; versions 1-3 feed the IDCT's
// rounding into every later prediction, where extrapolation can amplify it without bound.
void reconstruct_frame(FrameWork& w, const double* prediction, double step, double* recon) {
    size_t n = w.q.size();
    if (w.mesh.active()) {
        mesh_inverse(w.mesh, w.b.data(), w.q.data(), step);
    } else if (w.coefficients) {
        dequantize(w.b.data(), w.q.data(), n, step);
    } else {
        dequantize(w.a.data(), w.q.data(), n, step);
        w.dct->inverse(w.b.data(), w.a.data());
    }
    for (size_t i = 0; i < n; ++i)
        recon[i] = prediction[i] + w.b[i];
}

// A reconstruction as float positions: through the IDCT when it holds coefficients. That IDCT
// is the one implementation-dependent step of version 4, and nothing reads its output back.
void output_frame(FrameWork& w, const double* recon, float* out, size_t vertex_count) {
    if (w.coefficients) {
        w.dct->inverse(w.b.data(), recon);
        recon = w.b.data();
    }
    restore_axes(out, recon, vertex_count);
}

uint64_t sum_abs(const int64_t* q, size_t n) {
    uint64_t s = 0;
    for (size_t i = 0; i < n; ++i)
        s += q[i] < 0 ? uint64_t(0) - uint64_t(q[i]) : uint64_t(q[i]);
    return s;
}

// ---------------------------------------------------------------------------------------------
// Parsing

struct PacketEntry {
    uint32_t index;
    hdmc_frame_type type;
    uint32_t reference_count;
    uint32_t references[2];
    size_t payload_offset;
    uint32_t payload_size;
    size_t start, end; // the whole packet, type byte to CRC
};

struct ParsedStream {
    hdmc_stream_info info{};
    size_t connectivity_offset = 0; // of the connectivity payload
    size_t connectivity_size = 0;
    std::vector<PacketEntry> packets;   // coding order
    std::vector<uint32_t> coding_order; // display index -> packet position
};

hdmc_result parse_header(hdmc_stream_info* info, ByteReader& r, const uint8_t* data) {
    if (r.remaining() < 4) return HDMC_ERROR_TRUNCATED;
    if (std::memcmp(data, format::kMagic, 4) != 0) return HDMC_ERROR_BAD_MAGIC;
    r.skip(4);
    if (r.remaining() < 1) return HDMC_ERROR_TRUNCATED;
    uint32_t version = r.u8();
    if (version == 0) return HDMC_ERROR_CORRUPT;
    if (version > HDMC_FORMAT_VERSION) return HDMC_ERROR_UNSUPPORTED_VERSION;
    if (r.remaining() < format::kHeaderBytes - 5) return HDMC_ERROR_TRUNCATED;
    uint32_t mode = r.u8(), structure = r.u8(), flags = r.u8();
    info->version = version;
    info->vertex_count = r.u32();
    info->frame_count = r.u32();
    info->triangle_count = r.u32();
    info->step = r.f64();
    info->b_frames = r.u32();
    info->ltr_period = r.u32();
    uint32_t crc = r.u32();
    if (crc != crc32(data, format::kHeaderBytes - 4)) return HDMC_ERROR_CHECKSUM;
    // Version 1 knows paper mode only; best mode needs the connectivity it predicts along.
    bool mode_ok =
        mode == format::kModePaper ||
        (version >= format::kVersion2 && mode == format::kModeBest && info->triangle_count > 0);
    uint8_t known = version >= format::kVersion3 && mode == format::kModeBest
                        ? format::kFlagsKnownV3
                        : format::kFlagsKnown;
    if (!mode_ok || !structure_valid(int(structure)) || (flags & ~known)) return HDMC_ERROR_CORRUPT;
    if (!(info->step > 0) || !std::isfinite(info->step)) return HDMC_ERROR_CORRUPT;
    if (info->vertex_count == 0 || info->frame_count == 0) return HDMC_ERROR_CORRUPT;
    if (info->vertex_count > HDMC_MAX_VERTICES || info->frame_count > HDMC_MAX_FRAMES ||
        info->triangle_count > HDMC_MAX_TRIANGLES)
        return HDMC_ERROR_LIMIT;
    info->mode = hdmc_mode(mode);
    info->domain = domain_of(version, mode);
    info->structure = hdmc_structure(structure);
    info->predictor = (flags & format::kFlagFirstOrderPredictor) ? HDMC_PREDICTOR_FIRST_ORDER
                                                                 : HDMC_PREDICTOR_ZERO_ORDER;
    info->k_source = (flags & format::kFlagKFromValues) ? HDMC_K_FROM_VALUES : HDMC_K_FROM_INDICES;
    info->bipred =
        (flags & format::kFlagBipredDistance) ? HDMC_BIPRED_DISTANCE : HDMC_BIPRED_AVERAGE;
    info->separate_remainder_model = (flags & format::kFlagSeparateRemainderModel) ? 1 : 0;
    info->best_tools = (flags & format::kFlagContextCoding) ? HDMC_TOOL_CONTEXTS : 0;
    if (flags & format::kFlagParallelograms) info->best_tools |= HDMC_TOOL_PARALLELOGRAMS;
    info->header_bytes = format::kHeaderBytes;
    return HDMC_OK;
}

// A varint field that must fit 32 bits; distinguishes running out of bytes from bad values.
hdmc_result read_u32_varint(ByteReader& r, uint32_t* v) {
    uint64_t x = r.varint();
    if (r.failed()) return HDMC_ERROR_TRUNCATED;
    if (r.overlong() || x > 0xffffffffu) return HDMC_ERROR_CORRUPT;
    *v = uint32_t(x);
    return HDMC_OK;
}

// The header and the connectivity block: what every decoder needs intact.
hdmc_result parse_prefix(ParsedStream& s, ByteReader& r, const uint8_t* data, size_t size) {
    if (!data && size) return HDMC_ERROR_INVALID_ARGUMENT;
    hdmc_result res = parse_header(&s.info, r, data);
    if (res != HDMC_OK) return res;
    hdmc_stream_info& info = s.info;

    uint32_t connectivity_size;
    if ((res = read_u32_varint(r, &connectivity_size)) != HDMC_OK) return res;
    s.connectivity_offset = r.position();
    const uint8_t* connectivity = r.skip(connectivity_size);
    if (!connectivity || r.remaining() < 4) return HDMC_ERROR_TRUNCATED;
    if (r.u32() != crc32(connectivity, connectivity_size)) return HDMC_ERROR_CHECKSUM;
    s.connectivity_size = connectivity_size;
    // Raw indices have an exact size: T is checked against the block before anyone sizes a
    // buffer from it. The range-coded methods have no useful minimum (bytes past the end read
    // as zeros, so 2^26 repeated indices fit in one byte); the memory budget covers them.
    if (connectivity_size && connectivity[0] == format::kConnectivityRaw &&
        connectivity_size != 1 + 12 * uint64_t(info.triangle_count))
        return HDMC_ERROR_CORRUPT;
    if (connectivity_size && connectivity[0] == format::kConnectivityTraversal)
        info.best_tools |= HDMC_TOOL_TRAVERSAL_CONNECTIVITY;
    info.connectivity_bytes = r.position() - format::kHeaderBytes;
    return HDMC_OK;
}

// One packet's fields at r's position (r's base is data), its stored CRC returned unchecked in
// *stored. Cross-packet checks (index ranges, references) are the caller's.
hdmc_result read_packet_fields(ByteReader& r, PacketEntry& e, uint32_t* stored) {
    hdmc_result res;
    size_t start = r.position();
    if (r.remaining() < 1) return HDMC_ERROR_TRUNCATED;
    uint32_t type_byte = r.u8();
    uint32_t type = type_byte & kPacketTypeMask;
    e.reference_count = type_byte >> kPacketRefShift;
    if (type > format::kFrameStr || e.reference_count > 2) return HDMC_ERROR_CORRUPT;
    e.type = hdmc_frame_type(type);
    bool counts_ok = type == format::kFrameI   ? e.reference_count == 0
                     : type == format::kFrameB ? e.reference_count == 2
                                               : e.reference_count >= 1;
    if (!counts_ok) return HDMC_ERROR_CORRUPT;
    if ((res = read_u32_varint(r, &e.index)) != HDMC_OK) return res;
    for (uint32_t i = 0; i < e.reference_count; ++i)
        if ((res = read_u32_varint(r, &e.references[i])) != HDMC_OK) return res;
    for (uint32_t i = e.reference_count; i < 2; ++i)
        e.references[i] = 0;
    uint32_t payload_size;
    if ((res = read_u32_varint(r, &payload_size)) != HDMC_OK) return res;
    if (payload_size == 0) return HDMC_ERROR_CORRUPT; // the flags byte is always there
    e.payload_offset = r.position();
    e.payload_size = payload_size;
    if (!r.skip(payload_size) || r.remaining() < 4) return HDMC_ERROR_TRUNCATED;
    *stored = r.u32();
    e.start = start;
    e.end = r.position();
    return HDMC_OK;
}

// One packet's fields up to and including its CRC check, at r's position (r's base is data).
hdmc_result read_packet(ByteReader& r, const uint8_t* data, PacketEntry& e) {
    uint32_t stored;
    hdmc_result res = read_packet_fields(r, e, &stored);
    if (res != HDMC_OK) return res;
    if (stored != crc32(data + e.start, e.end - 4 - e.start)) return HDMC_ERROR_CHECKSUM;
    return HDMC_OK;
}

// Whether F packets can follow in `remaining` bytes: exactly, for a strict decoder (every packet
// costs kMinPacketBytes), loosely for a concealing one. Checked before anything is sized by F.
bool frame_count_fits(uint32_t frame_count, size_t remaining, bool concealing) {
    if (concealing) return frame_count <= std::max(kConcealFrameFloor, remaining);
    return frame_count <= remaining / kMinPacketBytes;
}

hdmc_result parse_stream(ParsedStream& s, const uint8_t* data, size_t size) {
    ByteReader r(data, size);
    hdmc_result res = parse_prefix(s, r, data, size);
    if (res != HDMC_OK) return res;
    hdmc_stream_info& info = s.info;

    if (!frame_count_fits(info.frame_count, r.remaining(), false)) return HDMC_ERROR_TRUNCATED;
    s.packets.resize(info.frame_count);
    s.coding_order.assign(info.frame_count, UINT32_MAX);
    for (uint32_t p = 0; p < info.frame_count; ++p) {
        PacketEntry& e = s.packets[p];
        if ((res = read_packet(r, data, e)) != HDMC_OK) return res;
        if (e.index >= info.frame_count || s.coding_order[e.index] != UINT32_MAX)
            return HDMC_ERROR_CORRUPT;
        for (uint32_t i = 0; i < e.reference_count; ++i) {
            uint32_t ref = e.references[i];
            // References must be decoded before their users, so they precede them here.
            if (ref >= info.frame_count || s.coding_order[ref] == UINT32_MAX)
                return HDMC_ERROR_MISSING_REFERENCE;
        }
        if (e.reference_count == 2 && e.references[0] == e.references[1]) return HDMC_ERROR_CORRUPT;
        s.coding_order[e.index] = p;
    }
    if (r.remaining()) return HDMC_ERROR_TRAILING_DATA;
    info.total_bytes = size;
    return HDMC_OK;
}

// The offset after the packet at `at` as its own lengths tell it (its type byte's reference
// count and its length varint, whatever the other fields hold), or 0 when they do not fit.
size_t packet_end_guess(const uint8_t* data, size_t size, size_t at) {
    ByteReader r(data, size);
    r.skip(at);
    if (r.remaining() < 1) return 0;
    uint32_t refs = (r.u8() >> kPacketRefShift) & 3;
    for (uint32_t i = 0; i < refs + 1; ++i)
        r.varint(); // index and references
    uint64_t length = r.varint();
    if (r.failed() || length > r.remaining() || r.remaining() - length < 4) return 0;
    return r.position() + size_t(length) + 4;
}

struct Damage {
    uint32_t resyncs = 0;
    size_t damaged_bytes = 0;
};

// The product of two polynomials mod the CRC-32 polynomial, in the reflected form of a CRC
// register (bit 31 holds x^0).
uint32_t crc_multiply(uint32_t a, uint32_t b) {
    uint32_t p = 0;
    // Without branches: a's bits are as good as random, so branches on them mispredict.
    for (; a; a <<= 1) {
        p ^= b & (0u - (a >> 31));
        b = (b >> 1) ^ (0xedb88320u & (0u - (b & 1)));
    }
    return p;
}

// The CRC-32 of any span of a buffer in time independent of its length. A candidate packet
// can claim up to 1 + 30V bytes, so checking each offset of a damaged region by running the
// CRC over its span costs O(bytes x span): quadratic in the damage when V is large. But
// crc(A B) = crc(A) x^(8|B|) + crc(B) (the register's pre- and post-inversion cancel), so a
// span's CRC follows from the CRCs of the two prefixes ending where it starts and ends. They
// are kept every kStep bytes (size / 16 bytes of memory) and completed from there.
class SpanCrc {
  public:
    static constexpr size_t kStep = 64;

    SpanCrc(const uint8_t* data, size_t size) : data_(data), marks_(size / kStep + 1, 0) {
        for (size_t k = 1; k < marks_.size(); ++k)
            marks_[k] = crc32(data + (k - 1) * kStep, kStep, marks_[k - 1]);
    }

    uint32_t operator()(size_t begin, size_t end) const {
        static const PowerTable powers;
        uint32_t head = prefix(begin);
        for (size_t n = end - begin, j = 0; n; n >>= 8, ++j)
            if (n & 0xff) head = crc_multiply(powers.x8[j][n & 0xff], head);
        return head ^ prefix(end);
    }

  private:
    // x8[j][k] = x^(8 k 256^j): shifting a register over n zero bytes is one product per
    // non-zero byte of n.
    struct PowerTable {
        uint32_t x8[sizeof(size_t)][256];
        PowerTable() {
            uint32_t base = 0x80000000u >> 8; // x^8
            for (size_t j = 0; j < sizeof(size_t); ++j) {
                x8[j][0] = 0x80000000u;
                for (size_t k = 1; k < 256; ++k)
                    x8[j][k] = crc_multiply(x8[j][k - 1], base);
                base = crc_multiply(x8[j][255], base); // x^(8 256^(j + 1))
            }
        }
    };

    uint32_t prefix(size_t at) const {
        size_t k = at / kStep;
        return crc32(data_ + k * kStep, at - k * kStep, marks_[k]);
    }

    const uint8_t* data_;
    std::vector<uint32_t> marks_; // marks_[k]: the CRC of the first k kStep bytes
};

// Parses the packets of a possibly damaged stream: s.packets receives, in stream order, every
// packet whose CRC verifies and whose fields are possible (index and references < F, distinct,
// index not seen before); s.coding_order is left to the caller. Whatever lies between such
// packets is damage. After a packet that does not verify, the next packet is looked for first
// where the damaged packet's own lengths say it ends (only payload bytes were hit), then at
// every following byte: the first offset where a whole packet verifies wins. O(size): every
// candidate offset costs O(1) once the first resync has built a SpanCrc.
hdmc_result parse_stream_resilient(ParsedStream& s, const uint8_t* data, size_t size,
                                   Damage& damage) {
    ByteReader r(data, size);
    hdmc_result res = parse_prefix(s, r, data, size);
    if (res != HDMC_OK) return res;
    hdmc_stream_info& info = s.info;
    const size_t first = r.position();
    // Lost packets cost no bytes, so the per-packet bound of parse_stream cannot hold; this one
    // still keeps a tiny hostile input from costing per-frame memory for 2^24 frames.
    if (!frame_count_fits(info.frame_count, size - first, true)) return HDMC_ERROR_TRUNCATED;
    const uint64_t max_payload = 1 + 10 * uint64_t(info.vertex_count) * 3;
    std::vector<uint8_t> seen(info.frame_count, 0);

    // Built at the first resync: until then every CRC run was over a packet that verified (the
    // reading moved past it) but the one that failed.
    std::unique_ptr<SpanCrc> spans;
    constexpr size_t kDirectCrcBytes = 256; // shorter spans: crc32 is as fast as SpanCrc

    auto try_at = [&](size_t at, PacketEntry& e) {
        if (at >= size) return false;
        ByteReader pr(data, size);
        pr.skip(at);
        uint32_t stored;
        // Cheap field checks come before the CRC, which is the expensive one.
        if (read_packet_fields(pr, e, &stored) != HDMC_OK) return false;
        if (e.payload_size > max_payload || e.index >= info.frame_count || seen[e.index])
            return false;
        for (uint32_t i = 0; i < e.reference_count; ++i)
            if (e.references[i] >= info.frame_count || e.references[i] == e.index) return false;
        if (e.reference_count == 2 && e.references[0] == e.references[1]) return false;
        size_t crc_end = e.end - 4;
        uint32_t crc = spans && crc_end - at > kDirectCrcBytes ? (*spans)(at, crc_end)
                                                               : crc32(data + at, crc_end - at);
        return crc == stored;
    };

    size_t at = first;
    while (at < size) {
        PacketEntry e{};
        if (try_at(at, e)) {
            seen[e.index] = 1;
            s.packets.push_back(e);
            at = e.end;
            continue;
        }
        ++damage.resyncs;
        if (!spans) spans.reset(new SpanCrc(data, size));
        size_t next = size;
        // Where this packet would end if only its payload was hit.
        size_t guess = packet_end_guess(data, size, at);
        PacketEntry c{};
        if (guess > at && guess < size && try_at(guess, c)) {
            next = guess;
        } else {
            for (size_t q = at + 1; q < size; ++q)
                if (try_at(q, c)) {
                    next = q;
                    break;
                }
        }
        damage.damaged_bytes += next - at;
        at = next;
    }
    info.total_bytes = size;
    return HDMC_OK;
}

} // namespace
} // namespace hdmc

using namespace hdmc;

// -------------------------------------------------------------------------------------------------
// Results and options

extern "C" const char* hdmc_result_message(int result) {
    switch (result) {
    case HDMC_OK:
        return "success";
    case HDMC_ERROR_INVALID_ARGUMENT:
        return "invalid argument";
    case HDMC_ERROR_BUFFER_TOO_SMALL:
        return "destination buffer too small";
    case HDMC_ERROR_OUT_OF_MEMORY:
        return "out of memory";
    case HDMC_ERROR_BAD_MAGIC:
        return "not an HDMC stream (bad magic)";
    case HDMC_ERROR_UNSUPPORTED_VERSION:
        return "HDMC stream version not supported by this decoder";
    case HDMC_ERROR_TRUNCATED:
        return "HDMC stream is truncated";
    case HDMC_ERROR_CORRUPT:
        return "HDMC stream is corrupt (impossible field value)";
    case HDMC_ERROR_CHECKSUM:
        return "HDMC stream checksum mismatch";
    case HDMC_ERROR_TRAILING_DATA:
        return "unexpected bytes after the last HDMC packet";
    case HDMC_ERROR_LIMIT:
        return "counts exceed the HDMC format limits";
    case HDMC_ERROR_FRAME_RANGE:
        return "frame index out of range";
    case HDMC_ERROR_MISSING_REFERENCE:
        return "HDMC packet refers to a frame not decoded before it";
    case HDMC_ERROR_MEMORY_LIMIT:
        return "decoding this HDMC stream would exceed the memory limit";
    default:
        return "unknown error";
    }
}

extern "C" const char* hdmc_structure_name(hdmc_structure s) {
    switch (s) {
    case HDMC_STRUCTURE_IPP:
        return "ipp";
    case HDMC_STRUCTURE_IBP:
        return "ibp";
    case HDMC_STRUCTURE_LTR:
        return "ltr";
    case HDMC_STRUCTURE_HMOCC:
        return "hmocc";
    case HDMC_STRUCTURE_BASE:
        return "base";
    }
    return "?";
}

extern "C" const char* hdmc_frame_type_name(hdmc_frame_type t) {
    switch (t) {
    case HDMC_FRAME_I:
        return "I";
    case HDMC_FRAME_P:
        return "P";
    case HDMC_FRAME_B:
        return "B";
    case HDMC_FRAME_LTR:
        return "LTR";
    case HDMC_FRAME_STR:
        return "STR";
    }
    return "?";
}

extern "C" void hdmc_encode_options_default(hdmc_encode_options* o) {
    assert(o);
    std::memset(o, 0, sizeof(*o));
    o->step = 0.001;
    o->structure = HDMC_STRUCTURE_IBP;
    o->mode = HDMC_MODE_BEST;
    o->b_frames = 1;
    o->ltr_period = 8;
    o->predictor = HDMC_PREDICTOR_ZERO_ORDER;
    o->k_source = HDMC_K_FROM_VALUES;
    o->bipred = HDMC_BIPRED_AVERAGE;
    o->best_tools = HDMC_BEST_TOOLS_ALL;
    o->b_step_code = 2; // B frames at step * sqrt(2): docs/RESULTS.md, "best mode v3"
    o->deadzone = 0.3;  // docs/RESULTS.md, "Rate-distortion optimised quantization"
}

// -------------------------------------------------------------------------------------------------
// Encoder

extern "C" size_t hdmc_encode_bound(size_t vertex_count, size_t frame_count,
                                    size_t triangle_count) {
    size_t n = vertex_count * 3;
    size_t payload = 1 + kMaxVarint64 * n; // the raw fallback is never exceeded
    return format::kHeaderBytes + 5 + connectivity_bound(triangle_count * 3) + 4 +
           frame_count * (kMaxPacketHeader + payload + 4);
}

extern "C" hdmc_result hdmc_encode(unsigned char* destination, size_t destination_size,
                                   size_t* written, const float* positions, size_t vertex_count,
                                   size_t frame_count, const uint32_t* indices,
                                   size_t triangle_count, const hdmc_encode_options* options,
                                   float* reconstruction, hdmc_frame_info* frames) {
    assert(written && positions && options);
    assert(indices || triangle_count == 0);
    *written = 0;
    const hdmc_encode_options& o = *options;
    if (vertex_count == 0 || frame_count == 0) return HDMC_ERROR_INVALID_ARGUMENT;
    if (vertex_count > HDMC_MAX_VERTICES || frame_count > HDMC_MAX_FRAMES ||
        triangle_count > HDMC_MAX_TRIANGLES)
        return HDMC_ERROR_LIMIT;
    if (!(o.step > 0) || !std::isfinite(o.step) || !structure_valid(o.structure) ||
        (o.mode != HDMC_MODE_PAPER && o.mode != HDMC_MODE_BEST) || o.b_frames < 1 ||
        o.b_frames > 0xffff || o.ltr_period < 1 || o.ltr_period > 0xffff ||
        (o.predictor != HDMC_PREDICTOR_ZERO_ORDER && o.predictor != HDMC_PREDICTOR_FIRST_ORDER) ||
        (o.k_source != HDMC_K_FROM_INDICES && o.k_source != HDMC_K_FROM_VALUES) ||
        (o.bipred != HDMC_BIPRED_AVERAGE && o.bipred != HDMC_BIPRED_DISTANCE) ||
        (o.best_tools & ~uint32_t(HDMC_BEST_TOOLS_ALL)) || o.b_step_code > format::kMaxStepCode ||
        !(o.deadzone >= 0 && o.deadzone <= 0.5) ||
        (o.paper_version != 0 && o.paper_version != format::kVersion1 &&
         o.paper_version != format::kVersion4))
        return HDMC_ERROR_INVALID_ARGUMENT;
    // Best mode predicts along the connectivity: a stream without triangles cannot use it.
    if (o.mode == HDMC_MODE_BEST && triangle_count == 0) return HDMC_ERROR_INVALID_ARGUMENT;
    for (size_t i = 0; i < triangle_count * 3; ++i)
        if (indices[i] >= vertex_count) return HDMC_ERROR_INVALID_ARGUMENT;
    for (size_t i = 0; i < vertex_count * frame_count * 3; ++i)
        if (!std::isfinite(positions[i])) return HDMC_ERROR_INVALID_ARGUMENT;

    try {
        const size_t n = vertex_count * 3;
        std::vector<uint8_t> out;
        ByteWriter w(out);
        out.insert(out.end(), format::kMagic, format::kMagic + 4);
        // Paper mode is version 4 unless version 1 is asked for (then byte for byte as before);
        // best mode without its version-3 tools stays version 2.
        const bool best = o.mode == HDMC_MODE_BEST;
        const uint32_t tools = best ? o.best_tools : 0;
        const uint8_t version =
            !best ? (o.paper_version == format::kVersion1 ? format::kVersion1 : format::kVersion4)
                  : (tools ? format::kVersion3 : format::kVersion2);
        w.u8(version);
        w.u8(uint8_t(o.mode));
        w.u8(uint8_t(o.structure));
        uint8_t flags = header_flags(o.predictor, o.k_source, o.bipred, o.separate_remainder_model);
        if (tools & HDMC_TOOL_CONTEXTS) flags |= format::kFlagContextCoding;
        if (tools & HDMC_TOOL_PARALLELOGRAMS) flags |= format::kFlagParallelograms;
        w.u8(flags);
        w.u32(uint32_t(vertex_count));
        w.u32(uint32_t(frame_count));
        w.u32(uint32_t(triangle_count));
        w.f64(o.step);
        w.u32(o.b_frames);
        w.u32(o.ltr_period);
        w.u32(crc32(out.data(), out.size()));

        std::vector<uint8_t> connectivity;
        encode_connectivity(connectivity, indices, triangle_count * 3, uint32_t(vertex_count),
                            (tools & HDMC_TOOL_TRAVERSAL_CONNECTIVITY) != 0);
        w.varint(connectivity.size());
        w.bytes(connectivity.data(), connectivity.size());
        w.u32(crc32(connectivity.data(), connectivity.size()));

        std::vector<FramePlan> plan =
            plan_frames(o.structure, uint32_t(frame_count), o.b_frames, o.ltr_period, o.predictor);
        // The encoder holds every reconstruction: its input is O(F*V) already, and it keeps
        // the closed loop simple. The decoder is the one that must stream.
        std::vector<double> recon(frame_count * n);
        std::vector<uint64_t> frame_sum(frame_count, 0);
        FrameWork work(n, o.mode != HDMC_MODE_BEST);
        if (o.mode == HDMC_MODE_BEST)
            build_mesh_predictor(work.mesh, indices, triangle_count, uint32_t(vertex_count));
        work.mesh.blend = (tools & HDMC_TOOL_PARALLELOGRAMS) != 0;
        work.coefficients = domain_of(version, uint32_t(o.mode)) == HDMC_DOMAIN_COEFFICIENTS;
        std::vector<double> input(n), prediction(n);
        EntropyModels models(!carries_models(o.structure));
        std::vector<uint8_t> payload;

        for (size_t p = 0; p < plan.size(); ++p) {
            const FramePlan& f = plan[p];
            FrameCoding coding{};
            coding.write_k = f.type == HDMC_FRAME_I;
            coding.separate_remainder = o.separate_remainder_model != 0;
            if (tools & HDMC_TOOL_CONTEXTS) {
                coding.contexts = &work.mesh;
                if (f.type == HDMC_FRAME_B) coding.step_code = o.b_step_code;
            }
            const double step = frame_step(o.step, coding.step_code);
            reorder_axes(input.data(), positions + size_t(f.index) * n, vertex_count);
            const double* refs[2] = {nullptr, nullptr};
            for (uint32_t i = 0; i < f.reference_count; ++i)
                refs[i] = recon.data() + size_t(f.references[i]) * n;
            predict_frame(prediction.data(), n, f.index, f.type, f.reference_count, f.references,
                          refs, o.bipred);
            if (work.coefficients) {
                // The prediction is in the coefficient domain: transform the frame, not the
                // residual (the same thing in exact arithmetic, the DCT being linear).
                work.dct->forward(work.b.data(), input.data());
                for (size_t i = 0; i < n; ++i)
                    work.a[i] = work.b[i] - prediction[i];
                if (!quantize(work.q.data(), work.a.data(), n, step)) return HDMC_ERROR_LIMIT;
            } else if (work.mesh.active()) {
                for (size_t i = 0; i < n; ++i)
                    work.a[i] = input[i] - prediction[i];
                if (!mesh_forward(work.mesh, work.q.data(), work.a.data(), step, o.deadzone,
                                  work.b.data()))
                    return HDMC_ERROR_LIMIT;
            } else {
                for (size_t i = 0; i < n; ++i)
                    work.a[i] = input[i] - prediction[i];
                work.dct->forward(work.b.data(), work.a.data());
                if (!quantize(work.q.data(), work.b.data(), n, step)) return HDMC_ERROR_LIMIT;
            }
            uint64_t own_sum = sum_abs(work.q.data(), n);
            coding.k = golomb_k(coding.write_k ? own_sum : frame_sum[f.references[0]], n, o.step,
                                o.k_source);
            if (!carries_models(o.structure)) models.reset();
            payload.clear();
            FrameCounts counts = encode_frame_payload(payload, work.q.data(), n, coding, models);
            reconstruct_frame(work, prediction.data(), step, recon.data() + size_t(f.index) * n);
            frame_sum[f.index] = own_sum;

            size_t start = out.size();
            w.u8(uint8_t(f.type) | uint8_t(f.reference_count << kPacketRefShift));
            w.varint(f.index);
            for (uint32_t i = 0; i < f.reference_count; ++i)
                w.varint(f.references[i]);
            w.varint(payload.size());
            w.bytes(payload.data(), payload.size());
            w.u32(crc32(out.data() + start, out.size() - start));

            if (frames) {
                hdmc_frame_info& fi = frames[f.index];
                fi.index = f.index;
                fi.coding_order = uint32_t(p);
                fi.type = f.type;
                fi.reference_count = f.reference_count;
                fi.references[0] = f.references[0];
                fi.references[1] = f.references[1];
                fi.payload_bytes = uint32_t(payload.size());
                fi.golomb_k = coding.contexts ? 0 : coding.k; // context coding has no k
                fi.nonzero_count = counts.nonzero;
                fi.symbol_count = counts.symbols;
            }
            if (o.progress && !o.progress(o.progress_user, p + 1, plan.size()))
                return HDMC_ERROR_INVALID_ARGUMENT;
        }

        if (out.size() > destination_size) return HDMC_ERROR_BUFFER_TOO_SMALL;
        assert(destination);
        std::memcpy(destination, out.data(), out.size());
        *written = out.size();
        if (reconstruction)
            for (size_t f = 0; f < frame_count; ++f)
                output_frame(work, recon.data() + f * n, reconstruction + f * n, vertex_count);
        return HDMC_OK;
    } catch (const std::bad_alloc&) {
        return HDMC_ERROR_OUT_OF_MEMORY;
    }
}

// -------------------------------------------------------------------------------------------------
// Decoder

extern "C" hdmc_result hdmc_read_info(hdmc_stream_info* info, const unsigned char* data,
                                      size_t size) {
    assert(info);
    try {
        ParsedStream s;
        hdmc_result res = parse_stream(s, data, size);
        if (res == HDMC_OK) *info = s.info;
        return res;
    } catch (const std::bad_alloc&) {
        return HDMC_ERROR_OUT_OF_MEMORY;
    }
}

extern "C" hdmc_result hdmc_decode_connectivity(uint32_t* indices, size_t index_count,
                                                const unsigned char* data, size_t size) {
    try {
        ParsedStream s;
        hdmc_result res = parse_stream(s, data, size);
        if (res != HDMC_OK) return res;
        size_t needed = size_t(s.info.triangle_count) * 3;
        if (index_count < needed) return HDMC_ERROR_BUFFER_TOO_SMALL;
        assert(indices || needed == 0);
        return decode_connectivity(indices, needed, s.info.vertex_count,
                                   data + s.connectivity_offset, s.connectivity_size,
                                   s.info.version >= format::kVersion3);
    } catch (const std::bad_alloc&) {
        return HDMC_ERROR_OUT_OF_MEMORY;
    }
}

struct hdmc_decoder {
    const uint8_t* data;
    ParsedStream stream;
    hdmc_concealment concealment = HDMC_CONCEAL_NONE;
    // The decode order: every intact packet in stream order, and, with concealment, one step
    // per lost frame placed right after the last of its sources.
    struct Step {
        uint32_t frame;
        uint32_t packet; // into stream.packets, or kConcealed
        ConcealSources sources;
    };
    static constexpr uint32_t kConcealed = UINT32_MAX;
    std::vector<Step> steps;
    std::vector<uint32_t> position; // per frame: its step
    std::unique_ptr<FrameWork> work;
    std::vector<double> prediction;
    std::vector<uint32_t> last_use;   // per frame: last step that uses it
    std::vector<uint64_t> frame_sum;  // per frame: sum |q|, valid once decoded
    std::vector<uint8_t> sum_guessed; // per frame: frame_sum is a concealment's estimate
    std::vector<uint32_t> frame_k;
    std::vector<FrameCounts> frame_counts;
    std::vector<uint8_t> status;      // per frame: hdmc_frame_status
    std::vector<FramePlan> lost_plan; // per frame: the header's structure, for lost frames' info
    hdmc_damage_info damage{};
    struct Held {
        uint32_t frame;
        std::vector<double> recon;
    };
    std::vector<Held> held; // reconstructions that may still be needed
    std::vector<std::vector<double>> spare;
    // Per frame, scratch of hdmc_decoder_decode_frame, all zero between calls (made once, so
    // that a call costs what it decodes, not O(F)): queued for the closure walk, and how many
    // of the steps still to run read the frame.
    std::vector<uint8_t> queued;
    std::vector<uint32_t> pending;
    EntropyModels models{true};
    uint32_t models_next = 0; // HMOCC: step the carried models are ready for
    // HMOCC with concealment: first step after which the carried models are unknown.
    uint32_t models_broken = UINT32_MAX;

    Held* find(uint32_t frame) {
        for (Held& h : held)
            if (h.frame == frame) return &h;
        return nullptr;
    }
    // Drops held[i], keeping its buffer for reuse while fewer than kMaxSpare are kept.
    void release(size_t i) {
        if (spare.size() < kMaxSpare) spare.push_back(std::move(held[i].recon));
        held.erase(held.begin() + ptrdiff_t(i));
    }
    // The frames step s reads: its packet's references, or the sources of its concealment.
    uint32_t inputs(uint32_t s, uint32_t out[2]) const {
        const Step& st = steps[s];
        if (st.packet == kConcealed) {
            out[0] = st.sources.frames[0];
            out[1] = st.sources.frames[1];
            return st.sources.count;
        }
        const PacketEntry& e = stream.packets[st.packet];
        out[0] = e.references[0];
        out[1] = e.references[1];
        return e.reference_count;
    }
};

namespace {

// The Golomb-Rice parameters to try for a frame whose reference's sum is only estimated
// (the reference was concealed): the estimate, then its neighbours outwards. A wrong k almost
// never passes the payload checks (EOF placement, sign bytes ending the payload exactly).
uint32_t k_candidate(uint32_t guess, uint32_t attempt) {
    if (attempt == 0) return guess;
    uint32_t delta = (attempt + 1) / 2;
    if (attempt % 2) return guess + delta <= format::kMaxGolombK ? guess + delta : UINT32_MAX;
    return guess >= delta ? guess - delta : UINT32_MAX;
}

// Decodes packet p's indices into d.work->q, with models ready for it.
hdmc_result decode_indices(hdmc_decoder& d, uint32_t p) {
    const PacketEntry& e = d.stream.packets[p];
    const hdmc_stream_info& info = d.stream.info;
    size_t n = size_t(info.vertex_count) * 3;
    FrameCoding coding{};
    coding.write_k = e.type == HDMC_FRAME_I;
    coding.separate_remainder = info.separate_remainder_model != 0;
    if (info.best_tools & HDMC_TOOL_CONTEXTS) coding.contexts = &d.work->mesh;
    coding.k =
        coding.write_k ? 0 : golomb_k(d.frame_sum[e.references[0]], n, info.step, info.k_source);
    bool search = d.concealment != HDMC_CONCEAL_NONE && !coding.write_k && !coding.contexts &&
                  d.sum_guessed[e.references[0]] && !carries_models(info.structure);
    uint32_t guess = coding.k;
    uint32_t k = coding.k;
    FrameCounts counts;
    hdmc_result res = HDMC_ERROR_CORRUPT;
    for (uint32_t attempt = 0; attempt < 2 * format::kMaxGolombK + 2; ++attempt) {
        if (search) {
            coding.k = k_candidate(guess, attempt);
            if (coding.k == UINT32_MAX) continue;
        }
        if (!carries_models(info.structure)) d.models.reset();
        k = coding.k;
        res = decode_frame_payload(d.work->q.data(), n, d.data + e.payload_offset, e.payload_size,
                                   coding, d.models, &k, &counts);
        if (res == HDMC_OK || !search) break;
    }
    if (res != HDMC_OK) return res;
    // Only the Golomb-Rice parameter of later frames needs the sum; context coding has none.
    d.frame_sum[e.index] = coding.contexts ? 0 : sum_abs(d.work->q.data(), n);
    d.sum_guessed[e.index] = 0;
    d.frame_k[e.index] = coding.contexts ? 0 : k;
    d.frame_counts[e.index] = counts;
    return HDMC_OK;
}

// HMOCC's models depend on every earlier packet: replay their entropy decoding when a seek
// breaks the sequence. Every reference's sum is known because references precede users.
hdmc_result prepare_models(hdmc_decoder& d, uint32_t s) {
    if (!carries_models(d.stream.info.structure)) return HDMC_OK;
    if (d.models_broken < s) return HDMC_ERROR_CORRUPT; // a lost packet's statistics are missing
    if (d.models_next == s) return HDMC_OK;
    d.models = EntropyModels(false);
    for (uint32_t j = 0; j < s; ++j) {
        hdmc_result res = decode_indices(d, d.steps[j].packet);
        if (res != HDMC_OK) {
            if (d.concealment != HDMC_CONCEAL_NONE) d.models_broken = j;
            return res;
        }
    }
    d.models_next = s;
    return HDMC_OK;
}

// Step s into recon: a packet decoded on top of its (held) references, or a concealment.
hdmc_result decode_step(hdmc_decoder& d, uint32_t s, std::vector<double>& recon) {
    const hdmc_decoder::Step& st = d.steps[s];
    const hdmc_stream_info& info = d.stream.info;
    size_t n = size_t(info.vertex_count) * 3;
    uint32_t in[2];
    uint32_t count = d.inputs(s, in);
    const double* refs[2] = {nullptr, nullptr};
    bool exact = true;
    for (uint32_t i = 0; i < count; ++i) {
        hdmc_decoder::Held* h = d.find(in[i]);
        if (!h) return HDMC_ERROR_MISSING_REFERENCE;
        refs[i] = h->recon.data();
        exact = exact && d.status[in[i]] == HDMC_FRAME_EXACT;
    }
    recon.resize(n);
    if (st.packet == hdmc_decoder::kConcealed) {
        conceal_frame(recon.data(), n, st.frame, st.sources, refs);
        d.status[st.frame] = HDMC_FRAME_CONCEALED;
        d.frame_sum[st.frame] = count ? d.frame_sum[in[0]] : 0;
        d.sum_guessed[st.frame] = 1;
        return HDMC_OK;
    }
    const PacketEntry& e = d.stream.packets[st.packet];
    hdmc_result res = prepare_models(d, s);
    if (res == HDMC_OK) res = decode_indices(d, st.packet);
    if (res != HDMC_OK) {
        if (d.concealment == HDMC_CONCEAL_NONE) return res;
        // An intact packet that does not decode (its reference's statistics are lost, or it
        // was forged to pass its CRC): its prediction alone is the concealment.
        if (carries_models(info.structure)) {
            d.models_broken = std::min(d.models_broken, s);
            d.models_next = UINT32_MAX;
        }
        predict_frame(recon.data(), n, e.index, e.type, e.reference_count, e.references, refs,
                      info.bipred);
        d.status[e.index] = HDMC_FRAME_CONCEALED;
        d.frame_sum[e.index] = count ? d.frame_sum[in[0]] : 0;
        d.sum_guessed[e.index] = 1;
        d.frame_k[e.index] = 0;
        d.frame_counts[e.index] = FrameCounts();
        return HDMC_OK;
    }
    d.models_next = s + 1;
    predict_frame(d.prediction.data(), n, e.index, e.type, e.reference_count, e.references, refs,
                  info.bipred);
    reconstruct_frame(*d.work, d.prediction.data(),
                      frame_step(info.step, d.frame_counts[e.index].step_code), recon.data());
    d.status[e.index] = exact ? HDMC_FRAME_EXACT : HDMC_FRAME_DRIFTED;
    return HDMC_OK;
}

// Concealment: keeps the intact packets that can be decoded in stream order and schedules a
// concealment step for every other frame.
void schedule_damaged(hdmc_decoder& d, const std::vector<uint8_t>& marked) {
    ParsedStream& s = d.stream;
    const uint32_t frames = s.info.frame_count;
    std::vector<uint8_t> received(frames, 0);
    for (const PacketEntry& e : s.packets)
        received[e.index] = !marked[e.index];
    // A reference must be decoded before its user; a reference to a frame whose packet comes
    // later (only a forged stream has one) makes the user lost instead.
    std::vector<PacketEntry> kept;
    std::vector<uint32_t> pos(frames, UINT32_MAX);
    for (const PacketEntry& e : s.packets) {
        if (!received[e.index]) continue;
        bool ok = true;
        for (uint32_t i = 0; i < e.reference_count; ++i)
            ok = ok && !(received[e.references[i]] && pos[e.references[i]] == UINT32_MAX);
        if (!ok) {
            received[e.index] = 0;
            continue;
        }
        pos[e.index] = uint32_t(kept.size());
        kept.push_back(e);
    }
    s.packets.swap(kept);
    s.coding_order = pos;

    std::vector<uint32_t> first_user(frames, UINT32_MAX), received_list;
    for (uint32_t p = uint32_t(s.packets.size()); p-- > 0;)
        for (uint32_t i = 0; i < s.packets[p].reference_count; ++i)
            first_user[s.packets[p].references[i]] = p;
    for (uint32_t f = 0; f < frames; ++f)
        if (received[f]) received_list.push_back(f);

    // Lost frames go right after their last source (or first of all, without one), which is
    // before their first user because sources are chosen among the packets before it.
    std::vector<std::vector<hdmc_decoder::Step>> after(s.packets.size() + 1);
    for (uint32_t f = 0; f < frames; ++f) {
        if (received[f]) continue;
        hdmc_decoder::Step st{f, hdmc_decoder::kConcealed, {}};
        st.sources = choose_conceal_sources(d.concealment, f, received_list, pos, first_user[f]);
        uint32_t slot = 0;
        for (uint32_t i = 0; i < st.sources.count; ++i)
            slot = std::max(slot, pos[st.sources.frames[i]] + 1);
        after[slot].push_back(st);
        ++d.damage.lost_frames;
    }
    d.steps.clear();
    for (uint32_t p = 0; p <= s.packets.size(); ++p) {
        if (p > 0) d.steps.push_back({s.packets[p - 1].index, p - 1, {}});
        for (const hdmc_decoder::Step& st : after[p])
            d.steps.push_back(st);
    }
}

// The most decoded frames that later steps still read, over the decode order: what a decoder
// running every step in order must hold at once (a partial run holds a subset).
uint32_t max_live(const hdmc_decoder& d) {
    std::vector<int32_t> delta(d.steps.size() + 1, 0);
    for (uint32_t f = 0; f < d.position.size(); ++f)
        if (d.last_use[f] > d.position[f]) {
            ++delta[d.position[f] + 1];
            --delta[d.last_use[f] + 1];
        }
    int32_t live = 0, most = 0;
    for (int32_t x : delta)
        most = std::max(most, live += x);
    return uint32_t(most);
}

} // namespace

namespace {

// Bytes per vertex and per triangle of the best-mode mesh predictor and its build (shared by
// the encoder's and the decoder's bounds).
void add_predictor_memory(uint64_t& per_vertex, uint64_t& per_triangle) {
    // MeshPredictor: order, start, padded neighbours, parallelogram starts; per triangle at most
    // 6 earlier neighbours (u32) and 3 parallelograms of 3 u32, grown by insert (x2).
    per_vertex += 4 + 4 + 4 * MeshPredictor::kPadded + 4;
    per_triangle += 6 * 4 + 2 * 3 * 12;
    // build_mesh_predictor's temporaries: degree, first, fill, end, rank, the per-rank
    // parallelogram vectors (header and allocation slack); per triangle the adjacency (6 u32),
    // the opposite-vertex table (3 x 16) and the parallelograms (3 x 12, x2).
    per_vertex += 4 + 8 + 8 + 8 + 4 + 24 + 32;
    per_triangle += 6 * 4 + 3 * 16 + 2 * 3 * 12;
    // Per frame: the predictor's residual and both blend errors; the context coder's rank table.
    per_vertex += 3 * 24 + 4;
}

// The whole-frame DCT plan of N = 3V: twiddles, FFT stages, Rader convolutions and their
// transients. dct.cpp has no closed form; 256 bytes per element bounds the measured peak (199
// bytes at worst over 700 lengths, including N = 3p and 6p for primes p whose p - 1 is not
// 7-smooth) with a margin.
constexpr uint64_t kDctBytesPerVertex = 3 * 256;

uint64_t saturating_total(uint64_t fixed, uint64_t V, uint64_t per_vertex, uint64_t T,
                          uint64_t per_triangle, uint64_t F, uint64_t per_frame) {
    long double total = (long double)fixed + (long double)V * per_vertex +
                        (long double)T * per_triangle + (long double)F * per_frame;
    return total >= (long double)UINT64_MAX ? UINT64_MAX : uint64_t(total);
}

} // namespace

extern "C" size_t hdmc_encoder_memory(size_t vertex_count, size_t frame_count,
                                      size_t triangle_count, const hdmc_encode_options* options) {
    assert(options);
    const uint64_t V = vertex_count, T = triangle_count, F = frame_count;
    // FrameWork a, b, q, the input and the prediction (3V each); one frame's payload, at most
    // ten bytes a coordinate, grown x2.
    uint64_t per_vertex = 5 * 24 + 2 * 30, per_triangle = 0, fixed = 64 * 1024;
    if (options->mode == HDMC_MODE_BEST) {
        add_predictor_memory(per_vertex, per_triangle);
        // The connectivity coder: seen, the ring of recent neighbours and its counts; per
        // triangle the edge table (pairs of u64 and u32, grown x2), done flags, the edge hash
        // (u64 slots at half load, grown x2), the open stack (u64, grown x2) and its output.
        per_vertex += 1 + 4 * format::kTraversalRecent + 4;
        per_triangle += 2 * 3 * 16 + 1 + 2 * 2 * 3 * 8 + 2 * 3 * 8 + 16;
    } else {
        per_vertex += kDctBytesPerVertex;
    }
    // Per frame: its sum of |q| and its plan (grown x2); per vertex and frame its reconstruction
    // (3 doubles).
    uint64_t per_frame = 2 * sizeof(FramePlan) + 8;
    long double total = saturating_total(fixed, V, per_vertex, T, per_triangle, F, per_frame) +
                        (long double)V * F * 24;
    return total >= (long double)SIZE_MAX ? SIZE_MAX : size_t(total);
}

extern "C" size_t hdmc_decoder_memory(const hdmc_stream_info* info) {
    assert(info);
    // Every term is an upper bound of an allocation in this file, meshpredict.cpp,
    // connectivity.cpp, contexts.cpp or dct.cpp, in bytes per vertex (V), triangle (T) and
    // frame (F). Frame vectors are 3V doubles (24 bytes per vertex).
    const uint64_t V = info->vertex_count, T = info->triangle_count, F = info->frame_count;
    // FrameWork a, b, q and the prediction; the reconstructions: kMaxHeld held across calls,
    // HDMC_DECODER_MAX_LIVE more that one call's remaining steps read, kMaxSpare and the one
    // being decoded.
    uint64_t per_vertex = 3 * 24 + 24 + (kMaxHeld + HDMC_DECODER_MAX_LIVE + kMaxSpare + 1) * 24;
    uint64_t per_triangle = 0, fixed = 64 * 1024;
    if (info->mode == HDMC_MODE_BEST) {
        add_predictor_memory(per_vertex, per_triangle);
        // The decoded indices, alive while the predictor is built.
        per_triangle += 12;
        // Traversal decoding: seen, ring of kTraversalRecent, ring counts; per triangle 3
        // directed edges in an unordered_set (32-byte nodes, 16 of buckets) and the open stack
        // (u64, grown x2). Counted on top of the predictor's build, which follows it.
        per_vertex += 1 + 4 * format::kTraversalRecent + 4;
        per_triangle += 3 * 48 + 3 * 16;
    } else {
        per_vertex += kDctBytesPerVertex;
    }
    // Per frame: packets (the resilient parser's vector and the concealment's copy, each grown
    // x2), steps (grown x2, and the concealment's per-slot lists with their headers), the
    // structure's plan (and its copy), counts, and the u32/u64/u8 tables of the decoder, the
    // concealment scheduler and decode_frame's scratch.
    uint64_t per_frame = 4 * sizeof(PacketEntry) + 4 * sizeof(hdmc_decoder::Step) +
                         sizeof(std::vector<hdmc_decoder::Step>) + 32 + 2 * sizeof(FramePlan) +
                         sizeof(FrameCounts) + 4 * 8 + 8 + 8 * 4 + 6 * 1;
    uint64_t total = saturating_total(fixed, V, per_vertex, T, per_triangle, F, per_frame);
    return total > SIZE_MAX ? SIZE_MAX : size_t(total);
}

namespace {

// Structural checks and the memory budget, from the header and connectivity block alone:
// before anything is sized by F, V or T.
hdmc_result check_before_allocating(const uint8_t* data, size_t size, bool concealing,
                                    size_t max_memory) {
    ParsedStream s;
    ByteReader r(data, size);
    hdmc_result res = parse_prefix(s, r, data, size);
    if (res != HDMC_OK) return res;
    if (!frame_count_fits(s.info.frame_count, r.remaining(), concealing))
        return HDMC_ERROR_TRUNCATED;
    if (max_memory && hdmc_decoder_memory(&s.info) > max_memory) return HDMC_ERROR_MEMORY_LIMIT;
    return HDMC_OK;
}

} // namespace

extern "C" void hdmc_decoder_options_default(hdmc_decoder_options* options) {
    assert(options);
    std::memset(options, 0, sizeof(*options));
    options->concealment = HDMC_CONCEAL_NONE;
}

extern "C" hdmc_result hdmc_decoder_create_with_options(hdmc_decoder** decoder,
                                                        const unsigned char* data, size_t size,
                                                        const hdmc_decoder_options* options) {
    assert(decoder);
    *decoder = nullptr;
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    if (options) o = *options;
    if (o.concealment != HDMC_CONCEAL_NONE && o.concealment != HDMC_CONCEAL_REPEAT &&
        o.concealment != HDMC_CONCEAL_EXTRAPOLATE)
        return HDMC_ERROR_INVALID_ARGUMENT;
    if (o.concealment == HDMC_CONCEAL_NONE && o.lost_frame_count)
        return HDMC_ERROR_INVALID_ARGUMENT;
    assert(o.lost_frames || o.lost_frame_count == 0);
    try {
        std::unique_ptr<hdmc_decoder> d(new hdmc_decoder());
        d->concealment = o.concealment;
        hdmc_result res =
            check_before_allocating(data, size, o.concealment != HDMC_CONCEAL_NONE, o.max_memory);
        if (res != HDMC_OK) return res;
        if (o.concealment == HDMC_CONCEAL_NONE) {
            res = parse_stream(d->stream, data, size);
            if (res != HDMC_OK) return res;
            for (uint32_t p = 0; p < d->stream.packets.size(); ++p)
                d->steps.push_back({d->stream.packets[p].index, p, {}});
        } else {
            Damage damage;
            res = parse_stream_resilient(d->stream, data, size, damage);
            if (res != HDMC_OK) return res;
            std::vector<uint8_t> marked(d->stream.info.frame_count, 0);
            for (size_t i = 0; i < o.lost_frame_count; ++i) {
                if (o.lost_frames[i] >= d->stream.info.frame_count) return HDMC_ERROR_FRAME_RANGE;
                d->damage.marked_lost += !marked[o.lost_frames[i]];
                marked[o.lost_frames[i]] = 1;
            }
            d->damage.resyncs = damage.resyncs;
            d->damage.damaged_bytes = damage.damaged_bytes;
            schedule_damaged(*d, marked);
        }
        d->data = data;
        const hdmc_stream_info& info = d->stream.info;
        const uint32_t frames = info.frame_count;
        d->frame_sum.assign(frames, 0);
        d->sum_guessed.assign(frames, 0);
        d->frame_k.assign(frames, 0);
        d->frame_counts.assign(frames, FrameCounts());
        d->last_use.assign(frames, 0);
        d->position.assign(frames, 0);
        d->status.assign(frames, HDMC_FRAME_EXACT);
        for (uint32_t s = 0; s < d->steps.size(); ++s) {
            const hdmc_decoder::Step& st = d->steps[s];
            d->position[st.frame] = s;
            uint32_t in[2];
            uint32_t count = d->inputs(s, in);
            bool exact = true;
            for (uint32_t i = 0; i < count; ++i) {
                d->last_use[in[i]] = std::max(d->last_use[in[i]], s);
                exact = exact && d->status[in[i]] == HDMC_FRAME_EXACT;
            }
            // The status the framing predicts; decoding can only make it worse.
            bool concealed = st.packet == hdmc_decoder::kConcealed ||
                             (carries_models(info.structure) && d->models_broken < s);
            if (st.packet == hdmc_decoder::kConcealed)
                d->models_broken = std::min(d->models_broken, s);
            d->status[st.frame] = concealed ? HDMC_FRAME_CONCEALED
                                  : exact   ? HDMC_FRAME_EXACT
                                            : HDMC_FRAME_DRIFTED;
        }
        // Legal but never written by the encoder (its structures keep at most 4 live); beyond
        // it, the reconstructions held would no longer be bounded by hdmc_decoder_memory.
        if (max_live(*d) > HDMC_DECODER_MAX_LIVE) return HDMC_ERROR_LIMIT;
        if (o.concealment != HDMC_CONCEAL_NONE && d->damage.lost_frames) {
            d->lost_plan.resize(frames);
            uint32_t b = std::max<uint32_t>(1, std::min<uint32_t>(info.b_frames, 0xffff));
            uint32_t l = std::max<uint32_t>(1, std::min<uint32_t>(info.ltr_period, 0xffff));
            for (const FramePlan& f : plan_frames(info.structure, frames, b, l, info.predictor))
                d->lost_plan[f.index] = f;
        }
        if (carries_models(info.structure)) d->models = EntropyModels(false);
        *decoder = d.release();
        return HDMC_OK;
    } catch (const std::bad_alloc&) {
        return HDMC_ERROR_OUT_OF_MEMORY;
    }
}

extern "C" hdmc_result hdmc_decoder_create(hdmc_decoder** decoder, const unsigned char* data,
                                           size_t size) {
    return hdmc_decoder_create_with_options(decoder, data, size, nullptr);
}

extern "C" void hdmc_decoder_destroy(hdmc_decoder* decoder) {
    delete decoder;
}

extern "C" const hdmc_stream_info* hdmc_decoder_info(const hdmc_decoder* decoder) {
    assert(decoder);
    return &decoder->stream.info;
}

extern "C" hdmc_result hdmc_decoder_frame_info(const hdmc_decoder* decoder, uint32_t frame,
                                               hdmc_frame_info* info) {
    assert(decoder && info);
    if (frame >= decoder->stream.info.frame_count) return HDMC_ERROR_FRAME_RANGE;
    uint32_t s = decoder->position[frame];
    const hdmc_decoder::Step& st = decoder->steps[s];
    info->index = frame;
    info->coding_order = s;
    if (st.packet == hdmc_decoder::kConcealed) {
        // No packet: what the header's structure lays out there (informative).
        const FramePlan& f = decoder->lost_plan[frame];
        info->type = f.type;
        info->reference_count = f.reference_count;
        info->references[0] = f.references[0];
        info->references[1] = f.references[1];
        info->payload_bytes = 0;
    } else {
        const PacketEntry& e = decoder->stream.packets[st.packet];
        info->type = e.type;
        info->reference_count = e.reference_count;
        info->references[0] = e.references[0];
        info->references[1] = e.references[1];
        info->payload_bytes = e.payload_size;
    }
    info->golomb_k = decoder->frame_k[frame];
    info->nonzero_count = decoder->frame_counts[frame].nonzero;
    info->symbol_count = decoder->frame_counts[frame].symbols;
    return HDMC_OK;
}

extern "C" hdmc_result hdmc_decoder_frame_status(const hdmc_decoder* decoder, uint32_t frame,
                                                 hdmc_frame_status* status) {
    assert(decoder && status);
    if (frame >= decoder->stream.info.frame_count) return HDMC_ERROR_FRAME_RANGE;
    *status = hdmc_frame_status(decoder->status[frame]);
    return HDMC_OK;
}

extern "C" void hdmc_decoder_damage(const hdmc_decoder* decoder, hdmc_damage_info* damage) {
    assert(decoder && damage);
    *damage = decoder->damage;
}

extern "C" hdmc_result hdmc_decoder_packet_range(const hdmc_decoder* decoder, uint32_t frame,
                                                 size_t* offset, size_t* size) {
    assert(decoder && offset && size);
    if (frame >= decoder->stream.info.frame_count) return HDMC_ERROR_FRAME_RANGE;
    const hdmc_decoder::Step& st = decoder->steps[decoder->position[frame]];
    if (st.packet == hdmc_decoder::kConcealed) return HDMC_ERROR_MISSING_REFERENCE;
    const PacketEntry& e = decoder->stream.packets[st.packet];
    *offset = e.start;
    *size = e.end - e.start;
    return HDMC_OK;
}

// Decodes frame (checked < F) and returns it as float positions or, with values, as the
// binary64 reconstruction the decoder holds (both have room for 3V).
static hdmc_result decode_frame_into(hdmc_decoder& d, uint32_t frame, float* positions,
                                     double* values) {
    const hdmc_stream_info& info = d.stream.info;
    try {
        // O(V) buffers are made on first use: a hostile header alone (a huge vertex count in
        // 40 bytes) costs nothing until the caller commits an output buffer of that size.
        if (!d.work) {
            size_t n = size_t(info.vertex_count) * 3;
            std::unique_ptr<FrameWork> work(new FrameWork(n, info.mode != HDMC_MODE_BEST));
            work->coefficients = info.domain == HDMC_DOMAIN_COEFFICIENTS;
            if (info.mode == HDMC_MODE_BEST) {
                // The predictor's order comes from the connectivity (header checked T > 0).
                std::vector<uint32_t> indices(size_t(info.triangle_count) * 3);
                if (decode_connectivity(indices.data(), indices.size(), info.vertex_count,
                                        d.data + d.stream.connectivity_offset,
                                        d.stream.connectivity_size,
                                        info.version >= format::kVersion3) != HDMC_OK)
                    return HDMC_ERROR_CORRUPT;
                build_mesh_predictor(work->mesh, indices.data(), info.triangle_count,
                                     info.vertex_count);
                work->mesh.blend = (info.best_tools & HDMC_TOOL_PARALLELOGRAMS) != 0;
            }
            d.work = std::move(work);
            d.prediction.resize(n);
        }
        if (!d.find(frame)) {
            // The steps to run: frame's input closure, stopping at held frames.
            if (d.queued.empty()) {
                d.queued.assign(info.frame_count, 0);
                d.pending.assign(info.frame_count, 0);
            }
            std::vector<uint32_t> todo, stack{frame};
            d.queued[frame] = 1;
            while (!stack.empty()) {
                uint32_t f = stack.back();
                stack.pop_back();
                uint32_t s = d.position[f];
                todo.push_back(s);
                uint32_t in[2];
                uint32_t count = d.inputs(s, in);
                for (uint32_t i = 0; i < count; ++i) {
                    uint32_t r = in[i];
                    ++d.pending[r];
                    if (!d.queued[r] && !d.find(r)) {
                        d.queued[r] = 1;
                        stack.push_back(r);
                    }
                }
            }
            std::sort(todo.begin(), todo.end());
            hdmc_result res = HDMC_OK;
            for (uint32_t s : todo) {
                d.queued[d.steps[s].frame] = 0;
                uint32_t in[2];
                uint32_t count = d.inputs(s, in);
                if (res != HDMC_OK) { // after an error only the scratch is still to be cleared
                    for (uint32_t i = 0; i < count; ++i)
                        --d.pending[in[i]];
                    continue;
                }
                // Make room for this step: the frames later steps read are at most
                // HDMC_DECODER_MAX_LIVE (checked at creation), the rest can go.
                for (size_t i = 0; d.held.size() >= kMaxHeld && i < d.held.size();) {
                    if (d.pending[d.held[i].frame] == 0) {
                        d.release(i);
                    } else {
                        ++i;
                    }
                }
                std::vector<double> recon;
                if (!d.spare.empty()) {
                    recon.swap(d.spare.back());
                    d.spare.pop_back();
                }
                res = decode_step(d, s, recon);
                for (uint32_t i = 0; i < count; ++i)
                    --d.pending[in[i]];
                if (res != HDMC_OK) {
                    d.spare.push_back(std::move(recon));
                    continue;
                }
                d.held.push_back({d.steps[s].frame, std::move(recon)});
            }
            if (res != HDMC_OK) return res;
        }
        const std::vector<double>& recon = d.find(frame)->recon;
        if (positions) {
            output_frame(*d.work, recon.data(), positions, info.vertex_count);
        } else {
            std::memcpy(values, recon.data(), recon.size() * sizeof(double));
        }

        // Keep what later steps read, the frame just returned, and frames decoded ahead of
        // display order (IBP anchors) until they are shown.
        uint32_t now = d.position[frame];
        for (size_t i = 0; i < d.held.size();) {
            uint32_t f = d.held[i].frame;
            bool keep = f == frame || d.last_use[f] > now || f > frame;
            if (keep) {
                ++i;
            } else {
                d.release(i);
            }
        }
        // Frames decoded ahead are bounded by the structure, but a caller going backwards
        // could pile them up: cap what is held.
        while (d.held.size() > kMaxHeld) {
            auto victim =
                std::max_element(d.held.begin(), d.held.end(),
                                 [](const hdmc_decoder::Held& a, const hdmc_decoder::Held& b) {
                                     return a.frame < b.frame;
                                 });
            d.release(size_t(victim - d.held.begin()));
        }
        return HDMC_OK;
    } catch (const std::bad_alloc&) {
        return HDMC_ERROR_OUT_OF_MEMORY;
    }
}

extern "C" hdmc_result hdmc_decoder_decode_frame(hdmc_decoder* decoder, uint32_t frame,
                                                 float* positions, size_t position_count) {
    assert(decoder);
    const hdmc_stream_info& info = decoder->stream.info;
    if (frame >= info.frame_count) return HDMC_ERROR_FRAME_RANGE;
    if (position_count < size_t(info.vertex_count) * 3) return HDMC_ERROR_BUFFER_TOO_SMALL;
    assert(positions);
    return decode_frame_into(*decoder, frame, positions, nullptr);
}

extern "C" hdmc_result hdmc_decoder_decode_reconstruction(hdmc_decoder* decoder, uint32_t frame,
                                                          double* values, size_t value_count) {
    assert(decoder);
    const hdmc_stream_info& info = decoder->stream.info;
    if (frame >= info.frame_count) return HDMC_ERROR_FRAME_RANGE;
    if (value_count < size_t(info.vertex_count) * 3) return HDMC_ERROR_BUFFER_TOO_SMALL;
    assert(values);
    return decode_frame_into(*decoder, frame, nullptr, values);
}

extern "C" hdmc_result hdmc_decode_with_options(float* positions, size_t position_count,
                                                const unsigned char* data, size_t size,
                                                const hdmc_decoder_options* options) {
    // The caller's buffer is checked first, so that what the decoder allocates for V is never
    // more than a bounded multiple of what the caller already committed.
    {
        ParsedStream s;
        ByteReader r(data, size);
        hdmc_result res = parse_prefix(s, r, data, size);
        if (res != HDMC_OK) return res;
        if (position_count / (size_t(s.info.vertex_count) * 3) < s.info.frame_count)
            return HDMC_ERROR_BUFFER_TOO_SMALL;
    }
    hdmc_decoder* d = nullptr;
    hdmc_result res = hdmc_decoder_create_with_options(&d, data, size, options);
    if (res != HDMC_OK) return res;
    const hdmc_stream_info& info = d->stream.info;
    size_t n = size_t(info.vertex_count) * 3;
    // Decode order visits each step once with every reference still held.
    for (uint32_t s = 0; res == HDMC_OK && s < d->steps.size(); ++s) {
        uint32_t f = d->steps[s].frame;
        res = hdmc_decoder_decode_frame(d, f, positions + size_t(f) * n,
                                        position_count - size_t(f) * n);
    }
    hdmc_decoder_destroy(d);
    return res;
}

extern "C" hdmc_result hdmc_decode(float* positions, size_t position_count,
                                   const unsigned char* data, size_t size) {
    return hdmc_decode_with_options(positions, position_count, data, size, nullptr);
}
