#include "connectivity.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>

#include "bitstream.h"
#include "format.h"
#include "golomb.h"
#include "rangecoder.h"

namespace hdmc {

namespace {

// Exp-Golomb codes values >= 1.
uint64_t zigzag_plus_one(int64_t d) {
    return zigzag(d) + 1;
}
int64_t from_zigzag_plus_one(uint64_t e) {
    return unzigzag(e - 1);
}

uint64_t edge_key(uint32_t a, uint32_t b) {
    return (uint64_t(a) << 32) | b;
}

// The directed edges of the coded triangles: a set only ever asked "is this edge in it", so how
// it hashes does not reach the output. Open addressing (linear probing, load <= 1/2) over a
// bijective mix salted per set: std::hash of an integer is the identity, which a stream crafted
// to put its edges in one bucket (congruent modulo the bucket count) would make quadratic.
class EdgeSet {
  public:
    EdgeSet() : slots_(16, kEmpty), salt_(fresh_salt()) {}

    void insert(uint64_t key) {
        if (2 * (size_ + 1) > slots_.size()) grow();
        if (place(slots_, key)) ++size_;
    }
    bool contains(uint64_t key) const {
        const size_t mask = slots_.size() - 1;
        for (size_t i = slot(key, mask);; i = (i + 1) & mask) {
            if (slots_[i] == key) return true;
            if (slots_[i] == kEmpty) return false;
        }
    }

  private:
    static constexpr uint64_t kEmpty = ~uint64_t(0); // no edge: vertex indices are < 2^32 - 1

    static uint64_t mix(uint64_t z) { // splitmix64's finalizer
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    static uint64_t fresh_salt() {
        static std::atomic<uint64_t> counter{0};
        uint64_t clock = uint64_t(std::chrono::steady_clock::now().time_since_epoch().count());
        return mix(clock ^ mix(counter.fetch_add(1, std::memory_order_relaxed) +
                               uint64_t(reinterpret_cast<uintptr_t>(&counter))));
    }
    size_t slot(uint64_t key, size_t mask) const { return size_t(mix(key + salt_)) & mask; }

    // Returns whether key was new.
    bool place(std::vector<uint64_t>& slots, uint64_t key) const {
        const size_t mask = slots.size() - 1;
        for (size_t i = slot(key, mask);; i = (i + 1) & mask) {
            if (slots[i] == key) return false;
            if (slots[i] == kEmpty) {
                slots[i] = key;
                return true;
            }
        }
    }
    void grow() {
        std::vector<uint64_t> bigger(slots_.size() * 2, kEmpty);
        for (uint64_t key : slots_)
            if (key != kEmpty) place(bigger, key);
        slots_.swap(bigger);
    }

    std::vector<uint64_t> slots_;
    size_t size_ = 0;
    uint64_t salt_;
};

void encode_delta(std::vector<uint8_t>& out, const uint32_t* indices, size_t index_count) {
    out.push_back(format::kConnectivityDelta);
    ExpGolombModels m;
    RangeEncoder rc(out);
    uint32_t previous = 0;
    for (size_t i = 0; i < index_count; ++i) {
        m.put(rc, zigzag_plus_one(int64_t(indices[i]) - int64_t(previous)));
        previous = indices[i];
    }
    rc.finish();
}

hdmc_result decode_delta(uint32_t* indices, size_t index_count, uint32_t vertex_count,
                         RangeDecoder& rc) {
    ExpGolombModels m;
    uint32_t previous = 0;
    for (size_t i = 0; i < index_count; ++i) {
        uint64_t e;
        if (!m.get(rc, &e)) return HDMC_ERROR_CORRUPT;
        int64_t v = int64_t(previous) + from_zigzag_plus_one(e);
        if (v < 0 || v >= int64_t(vertex_count)) return HDMC_ERROR_CORRUPT;
        indices[i] = uint32_t(v);
        previous = indices[i];
    }
    return HDMC_OK;
}

// What coded a triangle's third vertex, reached across an open edge (x, y): also the context
// of the next edge's models.
enum Op : uint32_t { kOpNone = 0, kOpNew = 1, kOpCandidate = 2, kOpOther = 3 };

// Everything the traversal encoder and decoder both know, updated identically on both sides.
// The triangles come out in traversal order, each as (y, x, c) for the open edge (x, y) it was
// reached across, which keeps its orientation; seeds keep their own vertex order.
struct Traversal {
    uint32_t vertex_count;
    std::vector<uint8_t> seen;
    std::vector<uint32_t> recent;       // per vertex, a ring of kTraversalRecent neighbours
    std::vector<uint32_t> recent_count; // neighbours ever added to the ring
    EdgeSet coded;                      // directed edges of coded triangles
    std::vector<uint64_t> open;         // stack of directed edges still to look across
    uint32_t next_new = 0;              // one past the last new vertex
    uint32_t op = kOpNone;              // of the previous open edge
    FrequencyModel has_triangle[4], is_new[4], is_candidate[4], seed_new;
    ExpGolombModels new_delta, candidate, other, seed_known;

    explicit Traversal(uint32_t v)
        : vertex_count(v), seen(v, 0), recent(size_t(v) * format::kTraversalRecent, 0),
          recent_count(v, 0) {
        for (int i = 0; i < 4; ++i) {
            has_triangle[i] = FrequencyModel(2);
            is_new[i] = FrequencyModel(2);
            is_candidate[i] = FrequencyModel(2);
        }
        seed_new = FrequencyModel(2);
    }

    void remember(uint32_t v, uint32_t w) {
        const uint32_t R = format::kTraversalRecent;
        uint32_t* ring = &recent[size_t(v) * R];
        uint32_t n = std::min(recent_count[v], R);
        for (uint32_t i = 0; i < n; ++i)
            if (ring[i] == w) return;
        ring[recent_count[v] % R] = w;
        ++recent_count[v];
    }

    void add(uint32_t a, uint32_t b, uint32_t c) {
        seen[a] = seen[b] = seen[c] = 1;
        const uint32_t t[3] = {a, b, c};
        for (int e = 0; e < 3; ++e) {
            uint32_t p = t[e], q = t[(e + 1) % 3];
            if (p == q) continue; // degenerate edges lead nowhere
            coded.insert(edge_key(p, q));
            open.push_back(edge_key(p, q));
            remember(p, q);
            remember(q, p);
        }
    }

    // The known vertices most likely to close a triangle across (x, y): y's remembered
    // neighbours, newest first, then x's; x and y themselves left out.
    uint32_t candidates(uint32_t x, uint32_t y, uint32_t* list) const {
        const uint32_t R = format::kTraversalRecent;
        uint32_t n = 0;
        for (uint32_t v : {y, x}) {
            const uint32_t* ring = &recent[size_t(v) * R];
            uint32_t count = recent_count[v], kept = std::min(count, R);
            for (uint32_t i = 0; i < kept; ++i) {
                uint32_t w = ring[(count - 1 - i) % R];
                if (w != x && w != y) list[n++] = w;
            }
        }
        return n;
    }
};

void encode_traversal(std::vector<uint8_t>& out, const uint32_t* indices, size_t triangle_count,
                      uint32_t vertex_count) {
    // Directed edge -> triangles having it, for finding the uncoded triangle across an edge.
    std::vector<std::pair<uint64_t, uint32_t>> by_edge;
    by_edge.reserve(triangle_count * 3);
    for (size_t t = 0; t < triangle_count; ++t) {
        const uint32_t* v = indices + t * 3;
        if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) continue; // only ever a seed
        for (int e = 0; e < 3; ++e)
            by_edge.push_back({edge_key(v[e], v[(e + 1) % 3]), uint32_t(t)});
    }
    std::sort(by_edge.begin(), by_edge.end());
    std::vector<uint8_t> done(triangle_count, 0);

    out.push_back(format::kConnectivityTraversal);
    Traversal s(vertex_count);
    RangeEncoder rc(out);
    size_t coded = 0, next_seed = 0;
    uint32_t list[2 * format::kTraversalRecent];
    while (coded < triangle_count) {
        if (s.open.empty()) {
            while (done[next_seed])
                ++next_seed;
            const uint32_t* v = indices + next_seed * 3;
            for (int i = 0; i < 3; ++i) {
                bool fresh = !s.seen[v[i]];
                rc.encode(s.seed_new, fresh);
                if (fresh) {
                    s.new_delta.put(rc, zigzag_plus_one(int64_t(v[i]) - int64_t(s.next_new)));
                    s.next_new = v[i] + 1;
                    s.seen[v[i]] = 1;
                } else {
                    s.seed_known.put(rc, zigzag_plus_one(int64_t(v[i]) - int64_t(s.next_new)));
                }
            }
            done[next_seed] = 1;
            s.add(v[0], v[1], v[2]);
            ++coded;
            continue;
        }
        uint64_t edge = s.open.back();
        s.open.pop_back();
        uint32_t x = uint32_t(edge >> 32), y = uint32_t(edge);
        if (s.coded.contains(edge_key(y, x))) continue; // both sides already coded
        auto it = std::lower_bound(by_edge.begin(), by_edge.end(),
                                   std::make_pair(edge_key(y, x), uint32_t(0)));
        while (it != by_edge.end() && it->first == edge_key(y, x) && done[it->second])
            ++it;
        uint32_t ctx = s.op;
        if (it == by_edge.end() || it->first != edge_key(y, x)) {
            rc.encode(s.has_triangle[ctx], 0);
            s.op = kOpNone;
            continue;
        }
        rc.encode(s.has_triangle[ctx], 1);
        uint32_t t = it->second;
        const uint32_t* v = indices + size_t(t) * 3;
        uint32_t c = v[0] != x && v[0] != y ? v[0] : (v[1] != x && v[1] != y ? v[1] : v[2]);
        bool fresh = !s.seen[c];
        rc.encode(s.is_new[ctx], fresh);
        if (fresh) {
            s.new_delta.put(rc, zigzag_plus_one(int64_t(c) - int64_t(s.next_new)));
            s.next_new = c + 1;
            s.op = kOpNew;
        } else {
            uint32_t n = s.candidates(x, y, list);
            uint32_t j = uint32_t(std::find(list, list + n, c) - list);
            rc.encode(s.is_candidate[ctx], j < n);
            if (j < n) {
                s.candidate.put(rc, j + 1);
                s.op = kOpCandidate;
            } else {
                s.other.put(rc, zigzag_plus_one(int64_t(c) - int64_t(y)));
                s.op = kOpOther;
            }
        }
        done[t] = 1;
        s.add(y, x, c);
        ++coded;
    }
    rc.finish();
}

hdmc_result decode_traversal(uint32_t* indices, size_t triangle_count, uint32_t vertex_count,
                             RangeDecoder& rc) {
    Traversal s(vertex_count);
    size_t coded = 0;
    uint32_t list[2 * format::kTraversalRecent];
    auto vertex_at = [&](uint32_t from, uint64_t e, uint32_t* v) {
        int64_t value = int64_t(from) + from_zigzag_plus_one(e);
        if (value < 0 || value >= int64_t(vertex_count)) return false;
        *v = uint32_t(value);
        return true;
    };
    while (coded < triangle_count) {
        uint32_t* out = indices + coded * 3;
        if (s.open.empty()) {
            for (int i = 0; i < 3; ++i) {
                uint64_t e;
                if (rc.decode(s.seed_new)) {
                    if (!s.new_delta.get(rc, &e) || !vertex_at(s.next_new, e, &out[i]) ||
                        s.seen[out[i]])
                        return HDMC_ERROR_CORRUPT;
                    s.next_new = out[i] + 1;
                    s.seen[out[i]] = 1;
                } else if (!s.seed_known.get(rc, &e) || !vertex_at(s.next_new, e, &out[i]) ||
                           !s.seen[out[i]]) {
                    return HDMC_ERROR_CORRUPT;
                }
            }
            s.add(out[0], out[1], out[2]);
            ++coded;
            continue;
        }
        uint64_t edge = s.open.back();
        s.open.pop_back();
        uint32_t x = uint32_t(edge >> 32), y = uint32_t(edge);
        if (s.coded.contains(edge_key(y, x))) continue;
        uint32_t ctx = s.op;
        if (!rc.decode(s.has_triangle[ctx])) {
            s.op = kOpNone;
            continue;
        }
        uint32_t c;
        uint64_t e;
        if (rc.decode(s.is_new[ctx])) {
            if (!s.new_delta.get(rc, &e) || !vertex_at(s.next_new, e, &c) || s.seen[c])
                return HDMC_ERROR_CORRUPT;
            s.next_new = c + 1;
            s.op = kOpNew;
        } else if (rc.decode(s.is_candidate[ctx])) {
            uint32_t n = s.candidates(x, y, list);
            if (!s.candidate.get(rc, &e) || e > n) return HDMC_ERROR_CORRUPT;
            c = list[e - 1];
            s.op = kOpCandidate;
        } else {
            if (!s.other.get(rc, &e) || !vertex_at(y, e, &c) || !s.seen[c] || c == x || c == y)
                return HDMC_ERROR_CORRUPT;
            s.op = kOpOther;
        }
        out[0] = y;
        out[1] = x;
        out[2] = c;
        s.add(y, x, c);
        ++coded;
    }
    return HDMC_OK;
}

} // namespace

size_t connectivity_bound(size_t index_count) {
    return 1 + 5 * index_count;
}

void encode_connectivity(std::vector<uint8_t>& out, const uint32_t* indices, size_t index_count,
                         uint32_t vertex_count, bool traversal) {
    size_t start = out.size();
    if (traversal)
        encode_traversal(out, indices, index_count / 3, vertex_count);
    else
        encode_delta(out, indices, index_count);
    // Raw little-endian indices when modelling does not pay (tiny or random meshes); this is
    // also what makes connectivity_bound hold.
    if (out.size() - start > 1 + 4 * index_count) {
        out.resize(start);
        ByteWriter w(out);
        w.u8(format::kConnectivityRaw);
        for (size_t i = 0; i < index_count; ++i)
            w.u32(indices[i]);
    }
}

hdmc_result decode_connectivity(uint32_t* indices, size_t index_count, uint32_t vertex_count,
                                const uint8_t* payload, size_t size, bool allow_traversal) {
    if (size < 1) return HDMC_ERROR_CORRUPT;
    if (payload[0] == format::kConnectivityRaw) {
        if (size != 1 + 4 * index_count) return HDMC_ERROR_CORRUPT;
        ByteReader r(payload + 1, size - 1);
        for (size_t i = 0; i < index_count; ++i) {
            indices[i] = r.u32();
            if (indices[i] >= vertex_count) return HDMC_ERROR_CORRUPT;
        }
        return HDMC_OK;
    }
    RangeDecoder rc(payload + 1, size - 1);
    hdmc_result res;
    if (payload[0] == format::kConnectivityDelta)
        res = decode_delta(indices, index_count, vertex_count, rc);
    else if (payload[0] == format::kConnectivityTraversal && allow_traversal &&
             index_count % 3 == 0)
        res = decode_traversal(indices, index_count / 3, vertex_count, rc);
    else
        return HDMC_ERROR_CORRUPT;
    if (res == HDMC_OK && !rc.consistent()) return HDMC_ERROR_CORRUPT;
    return res;
}

} // namespace hdmc
