// The built-in sample: a tube that twists about its axis and waves sideways, so that every
// frame differs from the last by a smooth, non-rigid motion (what the codec is built for).

#include <cassert>
#include <cmath>

#include "hdmc.h"

extern "C" size_t hdmc_sample_vertex_count(uint32_t rings, uint32_t segments) {
    return size_t(rings) * segments + 2;
}

extern "C" size_t hdmc_sample_triangle_count(uint32_t rings, uint32_t segments) {
    return 2 * size_t(rings) * segments;
}

extern "C" void hdmc_generate_sample(float* positions, uint32_t* indices, uint32_t rings,
                                     uint32_t segments, uint32_t frame_count) {
    assert(positions && indices && rings >= 2 && segments >= 3 && frame_count >= 1);
    const double pi = 3.14159265358979323846;
    const size_t v = hdmc_sample_vertex_count(rings, segments);
    const uint32_t bottom = rings * segments, top = bottom + 1;

    for (uint32_t f = 0; f < frame_count; ++f) {
        double t = 2.0 * pi * f / 48.0; // one cycle every 48 frames
        float* out = positions + size_t(f) * v * 3;
        auto put = [&](size_t i, double x, double y, double z) {
            out[i * 3 + 0] = float(x);
            out[i * 3 + 1] = float(y);
            out[i * 3 + 2] = float(z);
        };
        auto deform = [&](size_t i, double x, double y, double z) {
            double h = (y + 1.0) * 0.5; // 0 at the bottom, 1 at the top
            double twist = 1.2 * std::sin(t) * h;
            double c = std::cos(twist), s = std::sin(twist);
            double wave = 0.25 * std::sin(2.0 * pi * h - 1.5 * t) * h;
            double bulge = 1.0 + 0.15 * std::sin(3.0 * pi * h + t);
            put(i, (c * x - s * z) * bulge + wave, y, (s * x + c * z) * bulge);
        };
        for (uint32_t r = 0; r < rings; ++r) {
            double y = -1.0 + 2.0 * r / (rings - 1);
            for (uint32_t s = 0; s < segments; ++s) {
                double a = 2.0 * pi * s / segments;
                deform(size_t(r) * segments + s, 0.3 * std::cos(a), y, 0.3 * std::sin(a));
            }
        }
        deform(bottom, 0.0, -1.0, 0.0);
        deform(top, 0.0, 1.0, 0.0);
    }

    uint32_t* tri = indices;
    for (uint32_t r = 0; r + 1 < rings; ++r)
        for (uint32_t s = 0; s < segments; ++s) {
            uint32_t a = r * segments + s, b = r * segments + (s + 1) % segments;
            uint32_t c = a + segments, d = b + segments;
            *tri++ = a, *tri++ = c, *tri++ = b;
            *tri++ = b, *tri++ = c, *tri++ = d;
        }
    for (uint32_t s = 0; s < segments; ++s) {
        uint32_t a = s, b = (s + 1) % segments;
        *tri++ = bottom, *tri++ = a, *tri++ = b;
        uint32_t c = (rings - 1) * segments + s, d = (rings - 1) * segments + (s + 1) % segments;
        *tri++ = top, *tri++ = d, *tri++ = c;
    }
}
