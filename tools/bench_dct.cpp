// Times DctPlan::forward/inverse for the residual lengths the codec meets in practice.
// Not part of the CMake build; compile by hand:
//   g++ -O2 -std=c++17 -ffp-contract=off -Ilib tools/bench_dct.cpp lib/dct.cpp -o /tmp/bench_dct
//   /tmp/bench_dct [N ...]
#include "dct.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

namespace {

// Best of several batches: the minimum is the least noisy estimate on a shared machine.
template <class F> double best_microseconds(F&& f, size_t n) {
    const int reps = static_cast<int>(std::max<size_t>(3, 2000000 / (n + 1)));
    double best = 1e300;
    for (int batch = 0; batch < 7; ++batch) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < reps; ++i)
            f();
        const auto t1 = std::chrono::steady_clock::now();
        best = std::min(best, std::chrono::duration<double, std::micro>(t1 - t0).count() / reps);
    }
    return best;
}

} // namespace

int main(int argc, char** argv) {
    std::vector<size_t> sizes = {9090, 8712, 25293, 47490, 65536};
    if (argc > 1) {
        sizes.clear();
        for (int i = 1; i < argc; ++i)
            sizes.push_back(std::strtoul(argv[i], nullptr, 10));
    }
    std::printf("%8s %12s %12s %12s\n", "N", "plan_us", "forward_us", "inverse_us");
    for (size_t n : sizes) {
        std::mt19937 gen(12345);
        std::vector<double> x(n), y(n), z(n);
        for (double& v : x)
            v = gen() / 4294967296.0 * 2.0 - 1.0;

        const auto t0 = std::chrono::steady_clock::now();
        hdmc::DctPlan plan(n);
        const auto t1 = std::chrono::steady_clock::now();
        const double plan_us = std::chrono::duration<double, std::micro>(t1 - t0).count();

        const double fwd = best_microseconds([&] { plan.forward(y.data(), x.data()); }, n);
        const double inv = best_microseconds([&] { plan.inverse(z.data(), y.data()); }, n);
        double err = 0.0;
        for (size_t i = 0; i < n; ++i)
            err = std::max(err, std::abs(z[i] - x[i]));
        std::printf("%8zu %12.1f %12.2f %12.2f   (round-trip max err %.2g)\n", n, plan_us, fwd, inv,
                    err);
    }
    return 0;
}
