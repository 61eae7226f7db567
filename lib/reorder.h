// Axis reordering (paper section 2.1, matrix A): x of all vertices, then y, then z, so that the
// spatial transform sees runs of like coordinates.
#pragma once

#include <cstddef>

namespace hdmc {

// out[a * V + v] = in[v * 3 + a]
inline void reorder_axes(double* out, const float* in, size_t vertex_count) {
    for (size_t v = 0; v < vertex_count; ++v)
        for (size_t a = 0; a < 3; ++a)
            out[a * vertex_count + v] = double(in[v * 3 + a]);
}

// Inverse of reorder_axes, rounding to float.
inline void restore_axes(float* out, const double* in, size_t vertex_count) {
    for (size_t v = 0; v < vertex_count; ++v)
        for (size_t a = 0; a < 3; ++a)
            out[v * 3 + a] = float(in[a * vertex_count + v]);
}

} // namespace hdmc
