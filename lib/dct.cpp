// Orthonormal DCT-II / DCT-III of any length in O(N log N), double precision.
//
// The DCT is reduced to one complex FFT by Makhoul's reordering:
//   J. Makhoul, "A fast cosine transform in one and two dimensions", IEEE Trans. Acoust.,
//   Speech, Signal Process. 28(1):27-34, 1980.
// For even N the real length-N FFT is computed as a length-N/2 complex FFT plus a split step.
//
// The FFT is a Stockham autosort mixed-radix Cooley-Tukey (radices 2, 3, 4, 5, 7). Every prime
// factor p > 7 is one stage of length-p DFTs computed by Rader's algorithm, which turns each DFT
// into a cyclic convolution of length p - 1:
//   C. M. Rader, "Discrete Fourier transforms when the number of data samples is prime",
//   Proc. IEEE 56(6):1107-1108, 1968.
// When p - 1 is not smooth enough the convolution is instead zero-padded to a 7-smooth length
// >= 2(p-1) - 1, the linear-filtering embedding of
//   L. I. Bluestein, "A linear filtering approach to the computation of discrete Fourier
//   transform", IEEE Trans. Audio Electroacoust. 18(4):451-455, 1970,
// so a padded convolution never recurses and every length stays O(N log N).
//
// All length-p DFTs of a Rader stage run together as one batched FFT whose innermost loop is
// over the batch, so e.g. the 45 length-101 DFTs inside N = 9090 cost about as much as a smooth
// FFT of the same size, instead of 45 separate small transforms.
//
// Determinism: every output is a fixed sequence of IEEE double operations that depends only on
// N (no threads, no FMA contraction, no data-dependent control flow, no uninitialised reads).
// The two-lane vector type below performs exactly the operations of the scalar fallback, and
// the twiddles avoid CPU-dispatched libm code, so GCC and Clang at -O0..-O3, with or without
// -march=native, produce bit-identical results.
#include "dct.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

// The kernels must inline into their loops even at -O2, where GCC otherwise keeps the
// per-butterfly arrays in memory and runs several times slower.
#if defined(__GNUC__)
#define HDMC_INLINE inline __attribute__((always_inline))
#else
#define HDMC_INLINE inline
#endif

namespace hdmc {
namespace {

// A complex number {re, im}. With GCC/Clang it is a two-lane vector (SSE2 on x86-64, NEON on
// AArch64), which halves the instruction count of the butterflies at the default -O2, where the
// auto-vectoriser does next to nothing.
#if defined(__GNUC__)
typedef double Cpx __attribute__((vector_size(16)));
typedef long long CpxBits __attribute__((vector_size(16)));

HDMC_INLINE Cpx swap_parts(Cpx a) {
#if defined(__clang__)
    return __builtin_shufflevector(a, a, 1, 0);
#else
    return __builtin_shuffle(a, CpxBits{1, 0});
#endif
}
HDMC_INLINE Cpx conj(Cpx a) {
    return reinterpret_cast<Cpx>(reinterpret_cast<CpxBits>(a) ^ CpxBits{0, INT64_MIN});
}
#else
struct Cpx {
    double v[2];
    double operator[](int i) const { return v[i]; }
};
HDMC_INLINE Cpx operator+(Cpx a, Cpx b) {
    return {a.v[0] + b.v[0], a.v[1] + b.v[1]};
}
HDMC_INLINE Cpx operator-(Cpx a, Cpx b) {
    return {a.v[0] - b.v[0], a.v[1] - b.v[1]};
}
HDMC_INLINE Cpx operator*(Cpx a, Cpx b) {
    return {a.v[0] * b.v[0], a.v[1] * b.v[1]};
}
HDMC_INLINE Cpx swap_parts(Cpx a) {
    return {a.v[1], a.v[0]};
}
HDMC_INLINE Cpx conj(Cpx a) {
    return {a.v[0], -a.v[1]};
}
#endif

HDMC_INLINE Cpx splat(double c) {
    return Cpx{c, c};
}
HDMC_INLINE Cpx neg_i(Cpx a) {
    return conj(swap_parts(a));
} // -i * a
Cpx times_i(Cpx a) {
    return Cpx{-a[1], a[0]};
}

// A constant factor prepared so that a product is two lane-wise multiplies and one add:
// a * w = a * r + swap(a) * i. For w = x + iy, r = {x, x}, i = {-y, y}, which gives
// re = ar*x + ai*(-y) and im = ai*x + ar*y, bit-identical to the textbook formula.
struct Tw {
    Cpx r, i;
};
HDMC_INLINE Cpx mul(Cpx a, const Tw& w) {
    return a * w.r + swap_parts(a) * w.i;
}
Tw prepare(Cpx w) {
    return {Cpx{w[0], w[0]}, Cpx{-w[1], w[1]}};
}
// conj(a * w) in the same form: r = {x, -x}, i = {-y, -y}.
Tw prepare_conj_product(Cpx w) {
    return {Cpx{w[0], -w[0]}, Cpx{-w[1], -w[1]}};
}
// Products of plan-time constants. Written through the prepared form on purpose: GCC's SLP
// complex-multiply pattern turns the textbook formula into fmaddsub under -mfma even with
// -ffp-contract=off, which would make the tables depend on the target flags.
Cpx cmul(Cpx a, Cpx b) {
    return mul(a, prepare(b));
}

// exp(-2 pi i t / n), correctly rounded in all but rare cases. The angle is reduced exactly, in
// integers, to [0, pi/4] plus a multiple of pi/4 applied by exact reflections, so the rounding of
// 2 pi t / n never grows with t. cos/sin are taken in long double and rounded once: glibc
// implements those in plain extended-precision arithmetic, whereas double sin/cos dispatch to
// FMA or non-FMA variants by CPU, so this keeps the tables, and hence every output bit, the same
// on every x86-64 machine running the binary.
Cpx unit_root(uint64_t t, uint64_t n) {
    const long double half_pi = 1.570796326794896619231321691639751442L;
    t %= n;
    const uint64_t quadrant = 4 * t / n;       // exp(-i q pi/2) = (-i)^q
    const uint64_t rem = 4 * t - quadrant * n; // angle within the quadrant: (pi/2) rem / n
    const bool upper = 2 * rem > n;
    const uint64_t num = upper ? n - rem : rem;
    const long double a = half_pi * static_cast<long double>(num) / static_cast<long double>(n);
    double c = static_cast<double>(std::cos(a)), s = static_cast<double>(std::sin(a));
    if (upper) std::swap(c, s); // cos(pi/2 - a) = sin a
    // (c - i s) * (-i)^q
    switch (quadrant) {
    case 0:
        return Cpx{c, -s};
    case 1:
        return Cpx{-s, -c};
    case 2:
        return Cpx{-c, s};
    default:
        return Cpx{s, c};
    }
}

// r[t] = exp(-2 pi i t / n) for t < count <= n; entries that are exact reflections of earlier
// ones are copied rather than re-evaluated.
std::vector<Cpx> root_table(uint64_t n, size_t count) {
    std::vector<Cpx> r(count);
    for (size_t t = 0; t < count; ++t) {
        if (2 * t > n) {
            r[t] = conj(r[n - t]);
        } else if (n % 2 == 0 && 4 * t > n) {
            const Cpx u = r[n / 2 - t];
            r[t] = Cpx{-u[0], u[1]};
        } else if (n % 4 == 0 && 8 * t > n) {
            const Cpx u = r[n / 4 - t];
            r[t] = Cpx{-u[1], -u[0]};
        } else {
            r[t] = unit_root(t, n);
        }
    }
    return r;
}

std::vector<size_t> prime_factors(size_t n) {
    std::vector<size_t> f;
    for (size_t d = 2; d * d <= n; ++d) {
        while (n % d == 0) {
            f.push_back(d);
            n /= d;
        }
    }
    if (n > 1) f.push_back(n);
    return f;
}

bool is_7_smooth(size_t n) {
    for (size_t d : {2u, 3u, 5u, 7u}) {
        while (n % d == 0)
            n /= d;
    }
    return n == 1;
}

size_t smallest_7_smooth_at_least(size_t n) {
    while (!is_7_smooth(n))
        ++n;
    return n;
}

uint64_t pow_mod(uint64_t b, uint64_t e, uint64_t m) {
    uint64_t r = 1 % m;
    b %= m;
    while (e) {
        if (e & 1) r = r * b % m;
        b = b * b % m;
        e >>= 1;
    }
    return r;
}

// Products stay below 2^64 for p < 2^32, far beyond any length whose buffers fit in memory.
uint64_t primitive_root(uint64_t p) {
    const std::vector<size_t> f = prime_factors(static_cast<size_t>(p - 1));
    for (uint64_t g = 2;; ++g) {
        bool ok = true;
        for (size_t q : f)
            ok = ok && pow_mod(g, (p - 1) / q, p) != 1;
        if (ok) return g;
    }
}

// ------------------------------------------------------------------------------------------
// Plan-time cost model. It only decides, per prime p > 7, between the exact length-(p-1) Rader
// convolution and the padded 7-smooth one; rough real-flop counts are enough to rank the two.
// Because the padded form is always available, no prime costs more than O(p log p).

struct CostModel {
    std::map<size_t, double> fft_memo;
    std::map<size_t, size_t> conv_memo;

    static double small_radix_cost(size_t r) {
        switch (r) {
        case 2:
            return 5.0;
        case 3:
            return 8.0;
        case 4:
            return 8.5;
        case 5:
            return 12.0;
        default:
            return 15.5; // 7
        }
    }

    // Cost per point of the stage that handles prime factor p.
    double stage_cost(size_t p) {
        if (p <= 7) return small_radix_cost(p);
        const size_t len = conv_len(p);
        return (2.0 * fft_cost(len) + 6.0 * double(len) + 16.0 * double(p)) / double(p);
    }

    double fft_cost(size_t n) {
        const auto it = fft_memo.find(n);
        if (it != fft_memo.end()) return it->second;
        double per_point = 0.0;
        size_t twos = 0;
        for (size_t f : prime_factors(n)) {
            if (f == 2) {
                ++twos;
            } else {
                per_point += stage_cost(f);
            }
        }
        per_point += double(twos / 2) * small_radix_cost(4);
        per_point += double(twos % 2) * small_radix_cost(2);
        return fft_memo[n] = per_point * double(n);
    }

    size_t conv_len(size_t p) {
        const auto it = conv_memo.find(p);
        if (it != conv_memo.end()) return it->second;
        const size_t exact = p - 1;
        size_t best = exact;
        if (!is_7_smooth(exact)) {
            const size_t padded = smallest_7_smooth_at_least(2 * (p - 1) - 1);
            if (fft_cost(padded) + 6.0 * double(padded) < fft_cost(exact) + 6.0 * double(exact)) {
                best = padded;
            }
        }
        return conv_memo[p] = best;
    }
};

// ------------------------------------------------------------------------------------------
// Batched Stockham FFT: `batch` interleaved sequences, element j of sequence q at q + batch*j.
// Forward sign exp(-2 pi i jk/n), no scaling.

struct RaderStage;

class Fft {
  public:
    Fft(size_t n, size_t batch, CostModel& cm);
    ~Fft();
    Fft(const Fft&) = delete;
    Fft& operator=(const Fft&) = delete;

    // Transforms the n*batch values in a. Both buffers are clobbered; returns the one that holds
    // the result (which one depends only on the plan).
    Cpx* run(Cpx* a, Cpx* b);

  private:
    struct Stage {
        size_t radix = 0;
        size_t m = 0;                      // sub-length after this stage
        size_t s = 0;                      // stride = number of interleaved sequences
        std::vector<Tw> tw;                // tw[(p-1)*(radix-1) + k-1] = w_{radix*m}^{p*k}
        std::unique_ptr<RaderStage> rader; // set for primes > 7
    };
    std::vector<Stage> stages_;
};

struct RaderStage {
    size_t prime = 0;
    size_t len = 0;              // convolution length: prime - 1, or padded
    std::vector<size_t> gather;  // gather[r] = g^r mod p
    std::vector<size_t> scatter; // scatter[q] = g^-q mod p
    std::vector<Tw> kernel;      // DFT of the (padded) Rader sequence / len, as conj(a * k)
    std::unique_ptr<Fft> conv;   // length len, same batch as the stage
    std::vector<Cpx> buf1, buf2, dc;
};

Fft::~Fft() = default;

std::unique_ptr<RaderStage> make_rader(size_t p, size_t batch, CostModel& cm) {
    std::unique_ptr<RaderStage> rs(new RaderStage);
    rs->prime = p;
    rs->len = cm.conv_len(p);
    const size_t n = p - 1, len = rs->len;
    const uint64_t g = primitive_root(p);
    const uint64_t ginv = pow_mod(g, p - 2, p);
    rs->gather.resize(n);
    rs->scatter.resize(n);
    uint64_t a = 1, b = 1;
    for (size_t r = 0; r < n; ++r) {
        rs->gather[r] = static_cast<size_t>(a);
        rs->scatter[r] = static_cast<size_t>(b);
        a = a * g % p;
        b = b * ginv % p;
    }
    // X[g^-q] - x[0] = sum_r x[g^r] w^(g^(r-q)): a cyclic convolution with w^(g^-t). The padded
    // form places the negative lags at the top of the longer period.
    rs->conv.reset(new Fft(len, batch, cm));
    rs->buf1.assign(len * batch, Cpx{0.0, 0.0});
    rs->buf2.assign(len * batch, Cpx{0.0, 0.0});
    rs->dc.assign(batch, Cpx{0.0, 0.0});
    // The kernel spectrum comes from the stage's own batched plan, with the sequence in column 0
    // and the other columns zero, so no second plan of the same length is built.
    Cpx* seq = rs->buf1.data();
    for (size_t t = 0; t < n; ++t)
        seq[t * batch] = unit_root(rs->scatter[t], p);
    if (len != n) {
        for (size_t t = 1; t < n; ++t)
            seq[(len - t) * batch] = seq[(n - t) * batch];
    }
    const Cpx* spec = rs->conv->run(rs->buf1.data(), rs->buf2.data());
    rs->kernel.resize(len);
    const double scale = 1.0 / double(len);
    for (size_t k = 0; k < len; ++k) {
        rs->kernel[k] = prepare_conj_product(spec[k * batch] * splat(scale));
    }
    return rs;
}

Fft::Fft(size_t n, size_t batch, CostModel& cm) {
    std::vector<size_t> radices;
    const std::vector<size_t> f = prime_factors(n);
    size_t twos = 0;
    for (size_t x : f)
        twos += (x == 2);
    for (size_t i = 0; i < twos / 2; ++i)
        radices.push_back(4);
    if (twos % 2) radices.push_back(2);
    // Large primes go last: the last stage has m == 1, so its DFTs need no twiddles, and its
    // stride (the Rader batch) is as wide as it can be.
    for (size_t x : f) {
        if (x != 2) radices.push_back(x);
    }

    // A single stage has m == 1 and needs no twiddles (for a large prime n that saves a table).
    const std::vector<Cpx> roots = radices.size() > 1 ? root_table(n, n) : std::vector<Cpx>();
    size_t s = batch, len = n;
    for (size_t r : radices) {
        Stage st;
        st.radix = r;
        st.m = len / r;
        st.s = s;
        st.tw.resize((r - 1) * (st.m - 1));
        const size_t step = n / len; // w_len^t = w_n^(t * n/len)
        for (size_t p = 1; p < st.m; ++p) {
            for (size_t k = 1; k < r; ++k) {
                st.tw[(p - 1) * (r - 1) + k - 1] = prepare(roots[(p * k % len) * step]);
            }
        }
        if (r > 7) st.rader = make_rader(r, s, cm);
        stages_.push_back(std::move(st));
        s *= r;
        len /= r;
    }
}

// Small-radix DFT kernels, forward sign. The odd ones use the symmetric pairs a_j +- a_{R-j},
// which halves the multiplications of a direct DFT; constants are correctly rounded literals.
template <size_t R> struct Kernel;

template <> struct Kernel<2> {
    static HDMC_INLINE void run(Cpx* b, const Cpx* a) {
        b[0] = a[0] + a[1];
        b[1] = a[0] - a[1];
    }
};

template <> struct Kernel<4> {
    static HDMC_INLINE void run(Cpx* b, const Cpx* a) {
        const Cpx t0 = a[0] + a[2], t1 = a[0] - a[2];
        const Cpx t2 = a[1] + a[3], t3 = neg_i(a[1] - a[3]);
        b[0] = t0 + t2;
        b[2] = t0 - t2;
        b[1] = t1 + t3;
        b[3] = t1 - t3;
    }
};

template <> struct Kernel<3> {
    static HDMC_INLINE void run(Cpx* b, const Cpx* a) {
        const Cpx s1 = splat(0.866025403784438646763723170753);
        const Cpx t = a[1] + a[2], d = a[1] - a[2];
        b[0] = a[0] + t;
        const Cpx m = a[0] - splat(0.5) * t;
        const Cpx n = neg_i(s1 * d);
        b[1] = m + n;
        b[2] = m - n;
    }
};

template <> struct Kernel<5> {
    static HDMC_INLINE void run(Cpx* b, const Cpx* a) {
        const Cpx c1 = splat(0.309016994374947424102293417183);
        const Cpx c2 = splat(-0.809016994374947424102293417183);
        const Cpx s1 = splat(0.951056516295153572116439333379);
        const Cpx s2 = splat(0.587785252292473129168705954639);
        const Cpx t1 = a[1] + a[4], d1 = a[1] - a[4];
        const Cpx t2 = a[2] + a[3], d2 = a[2] - a[3];
        b[0] = a[0] + t1 + t2;
        const Cpx m1 = a[0] + c1 * t1 + c2 * t2;
        const Cpx m2 = a[0] + c2 * t1 + c1 * t2;
        const Cpx n1 = neg_i(s1 * d1 + s2 * d2);
        const Cpx n2 = neg_i(s2 * d1 - s1 * d2);
        b[1] = m1 + n1;
        b[4] = m1 - n1;
        b[2] = m2 + n2;
        b[3] = m2 - n2;
    }
};

template <> struct Kernel<7> {
    static HDMC_INLINE void run(Cpx* b, const Cpx* a) {
        const Cpx c1 = splat(0.623489801858733530525004884004);
        const Cpx c2 = splat(-0.222520933956314404288902564497);
        const Cpx c3 = splat(-0.900968867902419126236102319507);
        const Cpx s1 = splat(0.781831482468029808708444526674);
        const Cpx s2 = splat(0.974927912181823607018131682994);
        const Cpx s3 = splat(0.433883739117558120475768332849);
        const Cpx t1 = a[1] + a[6], d1 = a[1] - a[6];
        const Cpx t2 = a[2] + a[5], d2 = a[2] - a[5];
        const Cpx t3 = a[3] + a[4], d3 = a[3] - a[4];
        b[0] = a[0] + t1 + t2 + t3;
        // cos and sin of 2 pi jk/7 for k = 2, 3 are c1..c3, +-s1..s3 with jk reduced mod 7.
        const Cpx m1 = a[0] + c1 * t1 + c2 * t2 + c3 * t3;
        const Cpx m2 = a[0] + c2 * t1 + c3 * t2 + c1 * t3;
        const Cpx m3 = a[0] + c3 * t1 + c1 * t2 + c2 * t3;
        const Cpx n1 = neg_i(s1 * d1 + s2 * d2 + s3 * d3);
        const Cpx n2 = neg_i(s2 * d1 - s3 * d2 - s1 * d3);
        const Cpx n3 = neg_i(s3 * d1 - s1 * d2 + s2 * d3);
        b[1] = m1 + n1;
        b[6] = m1 - n1;
        b[2] = m2 + n2;
        b[5] = m2 - n2;
        b[3] = m3 + n3;
        b[4] = m3 - n3;
    }
};

// One Stockham pass of radix R: for each p < m and each sequence q < s, the R inputs
// x[q + s*(p + j*m)] are DFT'd, twiddled by w_{Rm}^{pk} and stored at y[q + s*(R*p + k)].
template <size_t R>
void radix_pass(const Cpx* __restrict x, Cpx* __restrict y, size_t m, size_t s, const Tw* tw) {
    const size_t js = s * m;
    for (size_t p = 0; p < m; ++p) {
        const Cpx* xp = x + s * p;
        Cpx* yp = y + s * R * p;
        const Tw* w = p ? tw + (p - 1) * (R - 1) : nullptr; // w[k-1] belongs to output k
        for (size_t q = 0; q < s; ++q) {
            Cpx a[R], b[R];
#pragma GCC unroll 8
            for (size_t j = 0; j < R; ++j)
                a[j] = xp[q + j * js];
            Kernel<R>::run(b, a);
            yp[q] = b[0];
            if (p == 0) {
#pragma GCC unroll 8
                for (size_t k = 1; k < R; ++k)
                    yp[q + k * s] = b[k];
            } else {
#pragma GCC unroll 8
                for (size_t k = 1; k < R; ++k)
                    yp[q + k * s] = mul(b[k], w[k - 1]);
            }
        }
    }
}

void rader_pass(RaderStage& rs, const Cpx* __restrict x, Cpx* __restrict y, size_t m, size_t s,
                const Tw* tw) {
    const size_t P = rs.prime, n = P - 1, len = rs.len, js = s * m;
    Cpx* buf1 = rs.buf1.data();
    Cpx* buf2 = rs.buf2.data();
    Cpx* dc = rs.dc.data();
    for (size_t p = 0; p < m; ++p) {
        const Cpx* xp = x + s * p;
        for (size_t q = 0; q < s; ++q)
            dc[q] = xp[q];
        for (size_t r = 0; r < n; ++r) {
            const Cpx* src = xp + rs.gather[r] * js;
            Cpx* dst = buf1 + r * s;
            for (size_t q = 0; q < s; ++q) {
                dst[q] = src[q];
                dc[q] = dc[q] + src[q];
            }
        }
        for (size_t i = n * s; i < len * s; ++i)
            buf1[i] = Cpx{0.0, 0.0};

        // The inverse transform of the convolution is conj(FFT(conj(.))), so one forward plan
        // serves both directions; the conjugations ride along with the kernel product.
        Cpx* f = rs.conv->run(buf1, buf2);
        Cpx* g = (f == buf1) ? buf2 : buf1;
        for (size_t k = 0; k < len; ++k) {
            const Tw kk = rs.kernel[k];
            Cpx* row = f + k * s;
            for (size_t q = 0; q < s; ++q)
                row[q] = mul(row[q], kk);
        }
        const Cpx* h = rs.conv->run(f, g);

        Cpx* yp = y + s * P * p;
        for (size_t q = 0; q < s; ++q)
            yp[q] = dc[q];
        for (size_t t = 0; t < n; ++t) {
            const size_t k = rs.scatter[t];
            const Cpx* src = h + t * s;
            Cpx* dst = yp + k * s;
            if (p == 0) {
                for (size_t q = 0; q < s; ++q)
                    dst[q] = xp[q] + conj(src[q]);
            } else {
                const Tw w = tw[(p - 1) * (P - 1) + k - 1];
                for (size_t q = 0; q < s; ++q)
                    dst[q] = mul(xp[q] + conj(src[q]), w);
            }
        }
    }
}

Cpx* Fft::run(Cpx* a, Cpx* b) {
    Cpx* x = a;
    Cpx* y = b;
    for (Stage& st : stages_) {
        const Tw* tw = st.tw.data();
        switch (st.radix) {
        case 2:
            radix_pass<2>(x, y, st.m, st.s, tw);
            break;
        case 3:
            radix_pass<3>(x, y, st.m, st.s, tw);
            break;
        case 4:
            radix_pass<4>(x, y, st.m, st.s, tw);
            break;
        case 5:
            radix_pass<5>(x, y, st.m, st.s, tw);
            break;
        case 7:
            radix_pass<7>(x, y, st.m, st.s, tw);
            break;
        default:
            rader_pass(*st.rader, x, y, st.m, st.s, tw);
            break;
        }
        std::swap(x, y);
    }
    return x;
}

} // namespace

// ------------------------------------------------------------------------------------------
// DCT via Makhoul: v[j] = x[2j], v[N-1-j] = x[2j+1]; V = DFT_N(v);
// X[k] = Re(W^k V[k]) and X[N-k] = -Im(W^k V[k]) with W = exp(-i pi / (2N)). Scale factors
// s(k) and the 1/N of the inverse are folded into the twiddles.

struct DctPlan::Impl {
    size_t n = 0;
    size_t half = 0; // N/2 for even N (packed real FFT), 0 for odd N (full complex FFT)
    std::unique_ptr<Fft> fft;
    std::vector<Cpx> a, b;
    // Even N, k in [1, N/2): forward Y = Z[k] t1[k] + conj(Z[M-k]) t2[k],
    //                        inverse conj(Z[k]) = P t1[k] + Q t3[k] (P, Q built from input).
    // Odd N, k in [1, N):    forward Y = 2 V[k] t1[k], inverse conj(V'[k]) = P t1[k].
    std::vector<Tw> t1, t2, t3;
};

DctPlan::DctPlan(size_t length) : impl_(new Impl) {
    Impl& d = *impl_;
    const size_t n = length;
    d.n = n;
    if (n < 2) return;
    CostModel cm;
    const uint64_t n4 = 4 * uint64_t(n);
    const double inv2n = 1.0 / std::sqrt(2.0 * double(n)); // = s(k)/2 for k > 0
    const Cpx one = {1.0, 0.0};
    if (n % 2 == 0) {
        const size_t M = n / 2;
        d.half = M;
        d.fft.reset(new Fft(M, 1, cm));
        d.a.assign(M, Cpx{0.0, 0.0});
        d.b.assign(M, Cpx{0.0, 0.0});
        d.t1.resize(M);
        d.t2.resize(M);
        d.t3.resize(M);
        std::vector<Cpx> W(M); // W^k / sqrt(2N); W^(M-k) comes from the same table
        for (size_t k = 1; k < M; ++k)
            W[k] = unit_root(k, n4) * splat(inv2n);
        for (size_t k = 1; k < M; ++k) {
            // Forward: V[k] = E + w^k O, E = (Zk + Zc)/2, O = -i (Zk - Zc)/2, Zc = conj(Z[M-k]),
            // w = exp(-2 pi i/N); so s W^k V[k] = Zk s/2 W^k (1 - i w^k) + Zc s/2 W^k (1 + i w^k).
            // Inverse: V'[k] = W^-k/sqrt(2N) (c[k] - i c[N-k]) and Z[k] = V'[k] (1 + i w^-k) +
            // conj(V'[M-k]) (1 - i w^-k); conjugated because the inverse FFT runs as
            // conj(FFT(conj Z)), its first factor is exactly the forward one.
            const Cpx iwk = times_i(unit_root(k, n));
            d.t1[k] = prepare(cmul(W[k], one - iwk));
            d.t2[k] = prepare(cmul(W[k], one + iwk));
            d.t3[k] = prepare(cmul(conj(W[M - k]), one + iwk));
        }
    } else {
        d.fft.reset(new Fft(n, 1, cm));
        d.a.assign(n, Cpx{0.0, 0.0});
        d.b.assign(n, Cpx{0.0, 0.0});
        d.t1.resize(n);
        for (size_t k = 1; k < n; ++k)
            d.t1[k] = prepare(unit_root(k, n4) * splat(inv2n));
    }
}

DctPlan::~DctPlan() = default;

size_t DctPlan::length() const {
    return impl_->n;
}

void DctPlan::forward(double* out, const double* in) {
    Impl& d = *impl_;
    const size_t n = d.n;
    if (n < 2) {
        if (n == 1) out[0] = in[0];
        return;
    }
    Cpx* a = d.a.data();
    const double r = 1.0 / std::sqrt(double(n));
    if (d.half) {
        const size_t M = d.half;
        // a[m] = v[2m] + i v[2m+1] with v[j] = in[2j] (j < M), in[2N-2j-1] (j >= M).
        for (size_t m = 0; m < M / 2; ++m)
            a[m] = Cpx{in[4 * m], in[4 * m + 2]};
        if (M % 2) a[M / 2] = Cpx{in[2 * M - 2], in[2 * M - 1]};
        for (size_t m = (M + 1) / 2; m < M; ++m) {
            a[m] = Cpx{in[2 * n - 4 * m - 1], in[2 * n - 4 * m - 3]};
        }
        const Cpx* Z = d.fft->run(a, d.b.data());
        out[0] = (Z[0][0] + Z[0][1]) * r;
        out[M] = (Z[0][0] - Z[0][1]) * r;
        for (size_t k = 1; k < M; ++k) {
            const Cpx y = mul(Z[k], d.t1[k]) + mul(conj(Z[M - k]), d.t2[k]);
            out[k] = y[0];
            out[n - k] = -y[1];
        }
    } else {
        const size_t h = (n + 1) / 2;
        for (size_t j = 0; j < h; ++j)
            a[j] = Cpx{in[2 * j], 0.0};
        for (size_t j = 0; j < n / 2; ++j)
            a[n - 1 - j] = Cpx{in[2 * j + 1], 0.0};
        const Cpx* V = d.fft->run(a, d.b.data());
        out[0] = V[0][0] * r;
        for (size_t k = 1; k < h; ++k) {
            const Cpx y = mul(V[k], d.t1[k]);
            out[k] = 2.0 * y[0];
            out[n - k] = -2.0 * y[1];
        }
    }
}

void DctPlan::inverse(double* out, const double* in) {
    Impl& d = *impl_;
    const size_t n = d.n;
    if (n < 2) {
        if (n == 1) out[0] = in[0];
        return;
    }
    Cpx* a = d.a.data();
    const double r = 1.0 / std::sqrt(double(n));
    if (d.half) {
        const size_t M = d.half;
        // conj(Z[0]), Z[0] = ((c0 + cM) + i (c0 - cM)) / sqrt(N).
        a[0] = Cpx{(in[0] + in[M]) * r, -((in[0] - in[M]) * r)};
        for (size_t k = 1; k < M; ++k) {
            const Cpx P = {in[k], in[n - k]};      // conj(c[k] - i c[N-k])
            const Cpx Q = {in[M - k], -in[M + k]}; // c[M-k] - i c[M+k]
            a[k] = mul(P, d.t1[k]) + mul(Q, d.t3[k]);
        }
        const Cpx* z = d.fft->run(a, d.b.data());
        // v[2m] + i v[2m+1] = conj(z[m]); undo the Makhoul reordering as in forward().
        for (size_t m = 0; m < M / 2; ++m) {
            out[4 * m] = z[m][0];
            out[4 * m + 2] = -z[m][1];
        }
        if (M % 2) {
            out[2 * M - 2] = z[M / 2][0];
            out[2 * M - 1] = -z[M / 2][1];
        }
        for (size_t m = (M + 1) / 2; m < M; ++m) {
            out[2 * n - 4 * m - 1] = z[m][0];
            out[2 * n - 4 * m - 3] = -z[m][1];
        }
    } else {
        a[0] = Cpx{in[0] * r, 0.0};
        for (size_t k = 1; k < n; ++k)
            a[k] = mul(Cpx{in[k], in[n - k]}, d.t1[k]);
        const Cpx* v = d.fft->run(a, d.b.data());
        // The spectrum is Hermitian, so the transform is real up to rounding; Re is the answer.
        const size_t h = (n + 1) / 2;
        for (size_t j = 0; j < h; ++j)
            out[2 * j] = v[j][0];
        for (size_t j = 0; j < n / 2; ++j)
            out[2 * j + 1] = v[n - 1 - j][0];
    }
}

// ------------------------------------------------------------------------------------------
// Direct transforms. The cosine argument pi (2n+1) k / (2N) is reduced exactly, in integers, to
// an index into one table of 4N cosines, and sums are accumulated in long double, so the
// reference is markedly more accurate than the fast path it is used to check.

namespace {
std::vector<long double> cos_table(size_t n) {
    const long double pi = 3.141592653589793238462643383279502884L;
    std::vector<long double> t(4 * n);
    for (size_t j = 0; j < 4 * n; ++j) {
        t[j] = std::cos(pi * static_cast<long double>(j) / (2.0L * static_cast<long double>(n)));
    }
    return t;
}
} // namespace

void dct_forward_reference(double* out, const double* in, size_t length) {
    const size_t n = length;
    if (n == 0) return;
    const std::vector<long double> c = cos_table(n);
    const size_t period = 4 * n;
    const long double s0 = std::sqrt(1.0L / n), s1 = std::sqrt(2.0L / n);
    for (size_t k = 0; k < n; ++k) {
        const size_t step = (2 * k) % period;
        size_t idx = k % period; // (2*0 + 1) * k
        long double acc = 0.0L;
        for (size_t i = 0; i < n; ++i) {
            acc += in[i] * c[idx];
            idx += step;
            if (idx >= period) idx -= period;
        }
        out[k] = static_cast<double>(acc * (k == 0 ? s0 : s1));
    }
}

void dct_inverse_reference(double* out, const double* in, size_t length) {
    const size_t n = length;
    if (n == 0) return;
    const std::vector<long double> c = cos_table(n);
    const size_t period = 4 * n;
    const long double s0 = std::sqrt(1.0L / n), s1 = std::sqrt(2.0L / n);
    for (size_t i = 0; i < n; ++i) {
        const size_t step = (2 * i + 1) % period;
        size_t idx = 0;
        long double acc = 0.0L;
        for (size_t k = 0; k < n; ++k) {
            acc += (k == 0 ? s0 : s1) * in[k] * c[idx];
            idx += step;
            if (idx >= period) idx -= period;
        }
        out[i] = static_cast<double>(acc);
    }
}

} // namespace hdmc
