// Orthonormal 1D DCT-II over a whole residual vector (paper section 2.2) and its inverse.
// O(N log N) for every length N, including lengths with large prime factors.
#pragma once

#include <cstddef>
#include <memory>

namespace hdmc {

// A plan holds the twiddles and scratch for one length. Not thread-safe: one plan per thread.
class DctPlan {
  public:
    explicit DctPlan(size_t length);
    ~DctPlan();
    DctPlan(const DctPlan&) = delete;
    DctPlan& operator=(const DctPlan&) = delete;

    size_t length() const;

    // out[k] = s(k) * sum_n in[n] * cos(pi * (n + 0.5) * k / N), s(0) = sqrt(1/N), s(k) =
    // sqrt(2/N). in and out must not overlap; both hold length() doubles.
    void forward(double* out, const double* in);

    // Exact inverse of forward (orthonormal DCT-III). in and out must not overlap.
    void inverse(double* out, const double* in);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Direct O(N^2) reference transforms, for tests only.
void dct_forward_reference(double* out, const double* in, size_t length);
void dct_inverse_reference(double* out, const double* in, size_t length);

} // namespace hdmc
