// Damaged streams: concealment of lost and corrupt packets, resynchronisation, drift and
// recovery (docs/FORMAT.md, "Damaged streams").

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "hdmc.h"
#include "test_util.h"

namespace {

struct Decoded {
    hdmc_result result = HDMC_OK;
    std::vector<float> positions; // frame-major
    std::vector<hdmc_frame_status> status;
    hdmc_damage_info damage{};
};

// Decodes every frame (display order, or reversed) through a decoder with options; the stream
// is copied into an allocation of exactly its size so that AddressSanitizer sees over-reads.
Decoded decode_with(const std::vector<uint8_t>& stream, hdmc_concealment c,
                    const std::vector<uint32_t>& lost = {}, bool reverse = false) {
    Decoded out;
    std::unique_ptr<unsigned char[]> exact(new unsigned char[stream.size() ? stream.size() : 1]);
    if (!stream.empty()) std::memcpy(exact.get(), stream.data(), stream.size());
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    o.concealment = c;
    o.lost_frames = lost.data();
    o.lost_frame_count = lost.size();
    hdmc_decoder* d = nullptr;
    out.result = hdmc_decoder_create_with_options(&d, exact.get(), stream.size(), &o);
    if (out.result != HDMC_OK) return out;
    const hdmc_stream_info* info = hdmc_decoder_info(d);
    size_t n = size_t(info->vertex_count) * 3;
    out.positions.assign(n * info->frame_count, 0.0f);
    out.status.assign(info->frame_count, HDMC_FRAME_EXACT);
    std::vector<float> frame(n);
    for (uint32_t i = 0; i < info->frame_count; ++i) {
        uint32_t f = reverse ? info->frame_count - 1 - i : i;
        hdmc_result r = hdmc_decoder_decode_frame(d, f, frame.data(), frame.size());
        if (r != HDMC_OK) {
            out.result = r;
            break;
        }
        std::memcpy(out.positions.data() + f * n, frame.data(), n * sizeof(float));
        REQUIRE(hdmc_decoder_frame_status(d, f, &out.status[f]) == HDMC_OK);
    }
    hdmc_decoder_damage(d, &out.damage);
    hdmc_decoder_destroy(d);
    return out;
}

// Removes the packet of display frame f from the stream.
std::vector<uint8_t> drop_frame(const std::vector<uint8_t>& stream, uint32_t f) {
    hdmc_decoder* d = nullptr;
    REQUIRE(hdmc_decoder_create(&d, stream.data(), stream.size()) == HDMC_OK);
    size_t offset = 0, size = 0;
    REQUIRE(hdmc_decoder_packet_range(d, f, &offset, &size) == HDMC_OK);
    hdmc_decoder_destroy(d);
    std::vector<uint8_t> out(stream.begin(), stream.begin() + offset);
    out.insert(out.end(), stream.begin() + offset + size, stream.end());
    return out;
}

size_t packet_offset(const std::vector<uint8_t>& stream, uint32_t f, size_t* size) {
    hdmc_decoder* d = nullptr;
    REQUIRE(hdmc_decoder_create(&d, stream.data(), stream.size()) == HDMC_OK);
    size_t offset = 0;
    REQUIRE(hdmc_decoder_packet_range(d, f, &offset, size) == HDMC_OK);
    hdmc_decoder_destroy(d);
    return offset;
}

bool frame_equal(const Decoded& a, const Decoded& b, uint32_t f, size_t n) {
    return std::memcmp(a.positions.data() + f * n, b.positions.data() + f * n, n * sizeof(float)) ==
           0;
}

hdmc_encode_options options(hdmc_structure s, uint32_t ltr_period = 4) {
    hdmc_encode_options o;
    hdmc_encode_options_default(&o);
    o.step = 0.002;
    o.structure = s;
    o.ltr_period = ltr_period;
    return o;
}

const size_t kN = 26 * 3; // small_stream: 26 vertices, 12 frames
const uint32_t kFrames = 12;

} // namespace

TEST_CASE("the default decoder and concealment agree with hdmc_decode on intact streams") {
    for (hdmc_structure s : {HDMC_STRUCTURE_IPP, HDMC_STRUCTURE_IBP, HDMC_STRUCTURE_LTR,
                             HDMC_STRUCTURE_HMOCC, HDMC_STRUCTURE_BASE}) {
        std::vector<uint8_t> stream = small_stream(options(s));
        std::vector<float> whole(kN * kFrames);
        REQUIRE(hdmc_decode(whole.data(), whole.size(), stream.data(), stream.size()) == HDMC_OK);
        for (hdmc_concealment c :
             {HDMC_CONCEAL_NONE, HDMC_CONCEAL_REPEAT, HDMC_CONCEAL_EXTRAPOLATE}) {
            for (bool reverse : {false, true}) {
                Decoded d = decode_with(stream, c, {}, reverse);
                REQUIRE(d.result == HDMC_OK);
                CHECK(std::memcmp(d.positions.data(), whole.data(), whole.size() * 4) == 0);
                for (hdmc_frame_status st : d.status)
                    CHECK(st == HDMC_FRAME_EXACT);
                CHECK(d.damage.lost_frames == 0);
                CHECK(d.damage.resyncs == 0);
                CHECK(d.damage.damaged_bytes == 0);
            }
        }
    }
}

TEST_CASE("decoder options are checked") {
    std::vector<uint8_t> stream = small_stream(options(HDMC_STRUCTURE_IPP));
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    hdmc_decoder* d = nullptr;
    uint32_t lost[] = {3};
    o.lost_frames = lost;
    o.lost_frame_count = 1;
    CHECK(hdmc_decoder_create_with_options(&d, stream.data(), stream.size(), &o) ==
          HDMC_ERROR_INVALID_ARGUMENT);  // lost frames need a concealment
    o.concealment = hdmc_concealment(3); // in the enum's range, not a mode
    CHECK(hdmc_decoder_create_with_options(&d, stream.data(), stream.size(), &o) ==
          HDMC_ERROR_INVALID_ARGUMENT);
    o.concealment = HDMC_CONCEAL_REPEAT;
    lost[0] = kFrames;
    CHECK(hdmc_decoder_create_with_options(&d, stream.data(), stream.size(), &o) ==
          HDMC_ERROR_FRAME_RANGE);
    CHECK(d == nullptr);
    // Without concealment a damaged stream is still an error.
    std::vector<uint8_t> damaged = drop_frame(stream, 5);
    CHECK(decode_with(damaged, HDMC_CONCEAL_NONE).result != HDMC_OK);
}

TEST_CASE("a dropped STR packet changes no frame at or after the next LTR frame") {
    std::vector<uint8_t> stream = small_stream(options(HDMC_STRUCTURE_LTR, 4));
    Decoded clean = decode_with(stream, HDMC_CONCEAL_NONE);
    REQUIRE(clean.result == HDMC_OK);
    for (hdmc_concealment c : {HDMC_CONCEAL_REPEAT, HDMC_CONCEAL_EXTRAPOLATE}) {
        for (uint32_t lost = 1; lost < kFrames; ++lost) {
            if (lost % 4 == 0) continue; // LTR frames: their damage runs down the LTR chain
            CAPTURE(lost);
            std::vector<uint8_t> damaged = drop_frame(stream, lost);
            for (int way = 0; way < 2; ++way) {
                // Bytes removed from the stream, or an intact packet marked lost.
                Decoded d =
                    way == 0 ? decode_with(damaged, c) : decode_with(stream, c, {lost}, true);
                REQUIRE(d.result == HDMC_OK);
                CHECK(d.damage.lost_frames == 1);
                uint32_t next_ltr = (lost / 4 + 1) * 4;
                for (uint32_t f = 0; f < kFrames; ++f) {
                    CAPTURE(f);
                    if (f < lost || f >= next_ltr) {
                        CHECK(d.status[f] == HDMC_FRAME_EXACT);
                        CHECK(frame_equal(d, clean, f, kN));
                    } else if (f == lost) {
                        CHECK(d.status[f] == HDMC_FRAME_CONCEALED);
                    } else {
                        CHECK(d.status[f] == HDMC_FRAME_DRIFTED);
                        CHECK_FALSE(frame_equal(d, clean, f, kN));
                    }
                }
            }
        }
    }
}

TEST_CASE("a dropped LTR packet drifts the LTR chain after it") {
    std::vector<uint8_t> stream = small_stream(options(HDMC_STRUCTURE_LTR, 4));
    Decoded d = decode_with(drop_frame(stream, 4), HDMC_CONCEAL_REPEAT);
    REQUIRE(d.result == HDMC_OK);
    for (uint32_t f = 0; f < 4; ++f)
        CHECK(d.status[f] == HDMC_FRAME_EXACT);
    CHECK(d.status[4] == HDMC_FRAME_CONCEALED);
    for (uint32_t f = 5; f < kFrames; ++f)
        CHECK(d.status[f] == HDMC_FRAME_DRIFTED);
}

TEST_CASE("in IPP a dropped packet changes every later frame") {
    std::vector<uint8_t> stream = small_stream(options(HDMC_STRUCTURE_IPP));
    Decoded clean = decode_with(stream, HDMC_CONCEAL_NONE);
    for (hdmc_concealment c : {HDMC_CONCEAL_REPEAT, HDMC_CONCEAL_EXTRAPOLATE}) {
        for (uint32_t lost = 1; lost + 1 < kFrames; ++lost) {
            CAPTURE(lost);
            Decoded d = decode_with(drop_frame(stream, lost), c);
            REQUIRE(d.result == HDMC_OK);
            for (uint32_t f = 0; f < lost; ++f)
                CHECK(frame_equal(d, clean, f, kN));
            CHECK(d.status[lost] == HDMC_FRAME_CONCEALED);
            for (uint32_t f = lost + 1; f < kFrames; ++f) {
                CAPTURE(f);
                CHECK(d.status[f] == HDMC_FRAME_DRIFTED);
                CHECK_FALSE(frame_equal(d, clean, f, kN));
            }
        }
    }
}

TEST_CASE("repeat copies the previous frame; extrapolate continues the last two") {
    std::vector<uint8_t> stream = small_stream(options(HDMC_STRUCTURE_LTR, 4));
    Decoded clean = decode_with(stream, HDMC_CONCEAL_NONE);
    Decoded r = decode_with(stream, HDMC_CONCEAL_REPEAT, {6, 7});
    Decoded e = decode_with(stream, HDMC_CONCEAL_EXTRAPOLATE, {6, 7});
    for (uint32_t f : {6u, 7u}) {
        CHECK(r.status[f] == HDMC_FRAME_CONCEALED);
        CHECK(frame_equal(r, clean, 5, kN));
        CHECK(std::memcmp(r.positions.data() + f * kN, clean.positions.data() + 5 * kN, kN * 4) ==
              0);
        for (size_t i = 0; i < kN; ++i) {
            double a = clean.positions[5 * kN + i], b = clean.positions[4 * kN + i];
            CHECK(e.positions[f * kN + i] ==
                  doctest::Approx(a + (f - 5.0) * (a - b)).epsilon(1e-5));
        }
    }
    // Frame 0 lost: the nearest later frame that does not depend on it is repeated.
    Decoded first = decode_with(drop_frame(small_stream(options(HDMC_STRUCTURE_IBP)), 0),
                                HDMC_CONCEAL_EXTRAPOLATE);
    REQUIRE(first.result == HDMC_OK);
    CHECK(first.status[0] == HDMC_FRAME_CONCEALED);
}

TEST_CASE("an IBP anchor lost drifts the B frames that reference it") {
    std::vector<uint8_t> stream = small_stream(options(HDMC_STRUCTURE_IBP));
    Decoded clean = decode_with(stream, HDMC_CONCEAL_NONE);
    Decoded d = decode_with(drop_frame(stream, 4), HDMC_CONCEAL_REPEAT); // anchors 0, 2, 4, ...
    REQUIRE(d.result == HDMC_OK);
    CHECK(d.status[2] == HDMC_FRAME_EXACT);
    CHECK(d.status[3] == HDMC_FRAME_DRIFTED);
    CHECK(d.status[4] == HDMC_FRAME_CONCEALED);
    // The concealment of anchor 4 repeats anchor 2: B frame 3 depends on 4 and cannot be used.
    CHECK(std::memcmp(d.positions.data() + 4 * kN, clean.positions.data() + 2 * kN, kN * 4) == 0);
    Decoded b = decode_with(drop_frame(stream, 3), HDMC_CONCEAL_REPEAT); // a B frame
    for (uint32_t f = 0; f < kFrames; ++f)
        CHECK(b.status[f] == (f == 3 ? HDMC_FRAME_CONCEALED : HDMC_FRAME_EXACT));
}

TEST_CASE("a corrupt payload or a corrupt length is concealed and the framing re-found") {
    std::vector<uint8_t> stream = small_stream(options(HDMC_STRUCTURE_LTR, 4));
    Decoded clean = decode_with(stream, HDMC_CONCEAL_NONE);
    size_t size = 0;
    size_t offset = packet_offset(stream, 5, &size);
    // Every byte of packet 5 in turn, type byte and length included.
    for (size_t i = 0; i < size; ++i) {
        CAPTURE(i);
        std::vector<uint8_t> damaged = stream;
        damaged[offset + i] ^= 0x5a;
        Decoded d = decode_with(damaged, HDMC_CONCEAL_REPEAT);
        REQUIRE(d.result == HDMC_OK);
        CHECK(d.damage.lost_frames == 1);
        CHECK(d.damage.resyncs == 1);
        CHECK(d.damage.damaged_bytes == size);
        CHECK(d.status[5] == HDMC_FRAME_CONCEALED);
        for (uint32_t f = 8; f < kFrames; ++f)
            CHECK(frame_equal(d, clean, f, kN));
    }
    // Garbage inserted between packets, and after the last one.
    std::vector<uint8_t> inserted = stream;
    inserted.insert(inserted.begin() + offset, {0x13, 0x07, 0x01, 0xff, 0x00});
    inserted.insert(inserted.end(), {1, 2, 3});
    Decoded d = decode_with(inserted, HDMC_CONCEAL_REPEAT);
    REQUIRE(d.result == HDMC_OK);
    CHECK(d.damage.lost_frames == 0);
    CHECK(d.damage.damaged_bytes == 8);
    CHECK(std::memcmp(d.positions.data(), clean.positions.data(), clean.positions.size() * 4) == 0);
}

TEST_CASE("a damaged header or connectivity block is a clean error") {
    std::vector<uint8_t> stream = small_stream(options(HDMC_STRUCTURE_LTR, 4));
    hdmc_stream_info info;
    REQUIRE(hdmc_read_info(&info, stream.data(), stream.size()) == HDMC_OK);
    size_t prefix = info.header_bytes + info.connectivity_bytes;
    for (size_t i = 0; i < prefix; ++i) {
        std::vector<uint8_t> damaged = stream;
        damaged[i] ^= 0x10;
        Decoded d = decode_with(damaged, HDMC_CONCEAL_EXTRAPOLATE);
        CHECK(d.result < 0);
    }
    for (size_t len = 0; len < prefix; ++len) {
        std::vector<uint8_t> cut(stream.begin(), stream.begin() + len);
        CHECK(decode_with(cut, HDMC_CONCEAL_REPEAT).result < 0);
    }
    // Everything after the prefix lost: every frame concealed (zero), no error.
    std::vector<uint8_t> bare(stream.begin(), stream.begin() + prefix);
    Decoded d = decode_with(bare, HDMC_CONCEAL_REPEAT);
    REQUIRE(d.result == HDMC_OK);
    CHECK(d.damage.lost_frames == kFrames);
    for (hdmc_frame_status s : d.status)
        CHECK(s == HDMC_FRAME_CONCEALED);
}

TEST_CASE("HMOCC: packets after a loss are concealed, the carried statistics being lost") {
    std::vector<uint8_t> stream = small_stream(options(HDMC_STRUCTURE_HMOCC));
    Decoded d = decode_with(drop_frame(stream, 5), HDMC_CONCEAL_REPEAT);
    Decoded r = decode_with(drop_frame(stream, 5), HDMC_CONCEAL_REPEAT, {}, true);
    REQUIRE(d.result == HDMC_OK);
    for (uint32_t f = 0; f < kFrames; ++f)
        CHECK(d.status[f] == (f < 5 ? HDMC_FRAME_EXACT : HDMC_FRAME_CONCEALED));
    CHECK(d.positions == r.positions);
}

TEST_CASE("concealment never fails or reads out of bounds, whatever is dropped or corrupted") {
    std::mt19937_64 rng(2024);
    std::vector<std::vector<uint8_t>> streams;
    for (hdmc_structure s : {HDMC_STRUCTURE_IPP, HDMC_STRUCTURE_IBP, HDMC_STRUCTURE_LTR,
                             HDMC_STRUCTURE_HMOCC, HDMC_STRUCTURE_BASE}) {
        for (hdmc_mode mode : {HDMC_MODE_BEST, HDMC_MODE_PAPER}) { // paper: version 4
            hdmc_encode_options o = options(s);
            o.mode = mode;
            streams.push_back(small_stream(o));
            o.predictor = HDMC_PREDICTOR_FIRST_ORDER;
            streams.push_back(small_stream(o));
        }
    }
    int trials = 0;
    for (int t = 0; t < 3000; ++t) {
        const std::vector<uint8_t>& clean = streams[size_t(t) % streams.size()];
        hdmc_stream_info info;
        REQUIRE(hdmc_read_info(&info, clean.data(), clean.size()) == HDMC_OK);
        size_t prefix = info.header_bytes + info.connectivity_bytes;
        std::vector<uint8_t> s = clean;
        // Drop random packets, then flip, insert or delete random bytes after the prefix.
        // Packets are removed from the back so that the earlier ranges stay valid.
        std::vector<std::pair<size_t, size_t>> ranges;
        for (uint32_t f = 0; f < kFrames; ++f) {
            size_t size = 0;
            size_t offset = packet_offset(clean, f, &size);
            ranges.push_back({offset, size});
        }
        std::sort(ranges.rbegin(), ranges.rend());
        for (const auto& r : ranges)
            if (rng() % 5 == 0) s.erase(s.begin() + r.first, s.begin() + r.first + r.second);
        int edits = int(rng() % 6);
        for (int e = 0; e < edits && s.size() > prefix; ++e) {
            size_t at = prefix + size_t(rng() % (s.size() - prefix));
            switch (rng() % 4) {
            case 0:
                s[at] ^= uint8_t(1 + rng() % 255);
                break;
            case 1:
                s.insert(s.begin() + at, uint8_t(rng()));
                break;
            case 2:
                s.erase(s.begin() + at);
                break;
            default:
                s.resize(at);
                break;
            }
        }
        if (t % 2) refresh_checksums(s); // forged CRCs reach the payload decoders
        std::vector<uint32_t> lost;
        if (rng() % 4 == 0) lost.push_back(uint32_t(rng() % kFrames));
        hdmc_concealment c = rng() % 2 ? HDMC_CONCEAL_REPEAT : HDMC_CONCEAL_EXTRAPOLATE;
        Decoded forward = decode_with(s, c, lost);
        Decoded backward = decode_with(s, c, lost, true);
        REQUIRE(forward.result == HDMC_OK);
        REQUIRE(backward.result == HDMC_OK);
        // The output does not depend on the order frames are asked for.
        CHECK(forward.positions == backward.positions);
        for (float v : forward.positions)
            REQUIRE(std::isfinite(v));
        ++trials;
    }
    CHECK(trials == 3000);
}

namespace {

// The binary64 values the decoder holds for frame f (coefficients in paper mode version 4).
std::vector<double> held_values(const std::vector<uint8_t>& stream, hdmc_concealment c,
                                const std::vector<uint32_t>& lost, uint32_t f) {
    hdmc_decoder_options o;
    hdmc_decoder_options_default(&o);
    o.concealment = c;
    o.lost_frames = lost.data();
    o.lost_frame_count = lost.size();
    hdmc_decoder* d = nullptr;
    REQUIRE(hdmc_decoder_create_with_options(&d, stream.data(), stream.size(), &o) == HDMC_OK);
    std::vector<double> v(kN);
    REQUIRE(hdmc_decoder_decode_reconstruction(d, f, v.data(), v.size()) == HDMC_OK);
    hdmc_decoder_destroy(d);
    return v;
}

} // namespace

TEST_CASE("paper mode: concealment works in the domain the references are held in") {
    // Version 4 holds DCT coefficients, version 1 positions; repeat and extrapolate are linear,
    // so they conceal the same frames either way.
    for (uint32_t version : {1u, 4u}) {
        CAPTURE(version);
        hdmc_encode_options o = options(HDMC_STRUCTURE_LTR, 4);
        o.mode = HDMC_MODE_PAPER;
        o.paper_version = version;
        std::vector<uint8_t> stream = small_stream(o);
        REQUIRE(stream[4] == version);
        Decoded clean = decode_with(stream, HDMC_CONCEAL_NONE);
        REQUIRE(clean.result == HDMC_OK);
        for (hdmc_concealment c : {HDMC_CONCEAL_REPEAT, HDMC_CONCEAL_EXTRAPOLATE}) {
            Decoded intact = decode_with(stream, c, {}, true);
            REQUIRE(intact.result == HDMC_OK);
            CHECK(intact.positions == clean.positions);
            // A lost STR frame drifts the STR frames after it, up to the next LTR frame.
            Decoded d = decode_with(drop_frame(stream, 5), c);
            REQUIRE(d.result == HDMC_OK);
            for (uint32_t f = 0; f < kFrames; ++f) {
                CAPTURE(f);
                if (f < 5 || f >= 8) {
                    CHECK(d.status[f] == HDMC_FRAME_EXACT);
                    CHECK(frame_equal(d, clean, f, kN));
                } else if (f == 5) {
                    CHECK(d.status[f] == HDMC_FRAME_CONCEALED);
                } else {
                    CHECK(d.status[f] == HDMC_FRAME_DRIFTED);
                    CHECK_FALSE(frame_equal(d, clean, f, kN));
                }
            }
        }
        Decoded r = decode_with(stream, HDMC_CONCEAL_REPEAT, {6, 7});
        Decoded e = decode_with(stream, HDMC_CONCEAL_EXTRAPOLATE, {6, 7});
        for (uint32_t f : {6u, 7u}) {
            CAPTURE(f);
            CHECK(r.status[f] == HDMC_FRAME_CONCEALED);
            CHECK(std::memcmp(r.positions.data() + f * kN, clean.positions.data() + 5 * kN,
                              kN * 4) == 0);
            // Held values: a copy of frame 5's, and the extrapolation of frames 5 and 4 in the
            // held domain, exactly as FORMAT.md 9.3 computes it.
            std::vector<double> h5 = held_values(stream, HDMC_CONCEAL_NONE, {}, 5);
            std::vector<double> h4 = held_values(stream, HDMC_CONCEAL_NONE, {}, 4);
            CHECK(held_values(stream, HDMC_CONCEAL_REPEAT, {6, 7}, f) == h5);
            std::vector<double> he = held_values(stream, HDMC_CONCEAL_EXTRAPOLATE, {6, 7}, f);
            for (size_t i = 0; i < kN; ++i) {
                double w = (double(f) - 5.0) / (5.0 - 4.0);
                REQUIRE(he[i] == h5[i] + w * (h5[i] - h4[i]));
                double a = clean.positions[5 * kN + i], b = clean.positions[4 * kN + i];
                CHECK(e.positions[f * kN + i] ==
                      doctest::Approx(a + (f - 5.0) * (a - b)).epsilon(1e-5));
            }
        }
        // In IPP every frame after a loss drifts, in either domain.
        hdmc_encode_options ipp = options(HDMC_STRUCTURE_IPP);
        ipp.mode = HDMC_MODE_PAPER;
        ipp.paper_version = version;
        std::vector<uint8_t> is = small_stream(ipp);
        Decoded ic = decode_with(is, HDMC_CONCEAL_NONE);
        Decoded id = decode_with(drop_frame(is, 3), HDMC_CONCEAL_EXTRAPOLATE);
        REQUIRE(id.result == HDMC_OK);
        for (uint32_t f = 4; f < kFrames; ++f) {
            CHECK(id.status[f] == HDMC_FRAME_DRIFTED);
            CHECK_FALSE(frame_equal(id, ic, f, kN));
        }
    }
}
