// Error concealment of lost frames (docs/FORMAT.md, "Damaged streams"): which decoded frames a
// lost frame is concealed from, and the concealed reconstruction itself. It knows nothing of
// the container; the streaming decoder in stream.cpp schedules it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hdmc.h"

namespace hdmc {

// At most this many received frames are examined on each side of a lost frame, so choosing
// sources stays O(1) per frame on hostile streams (real streams need the first one or two).
constexpr uint32_t kConcealSearch = 64;

struct ConcealSources {
    uint32_t count = 0;          // 0 (zero frame), 1 (repeat) or 2 (extrapolate)
    uint32_t frames[2] = {0, 0}; // display indices; frames[0] is the nearest
};

// Chooses the sources of lost frame `frame`. received: display indices of the frames that have
// an intact packet, ascending. position[f]: decode position of received frame f. Only frames
// decoded before `limit` (the position of the first packet that references the lost frame,
// UINT32_MAX if none) qualify, which is what keeps the decode order acyclic: a source never
// depends on the frame it conceals. Prefers the nearest earlier frames in display order;
// without one, the nearest later qualifying frame is repeated; without any, zero.
ConcealSources choose_conceal_sources(hdmc_concealment concealment, uint32_t frame,
                                      const std::vector<uint32_t>& received,
                                      const std::vector<uint32_t>& position, uint32_t limit);

// out[0..n) = the concealment of frame `frame` from its sources' reconstructions (same layout,
// positions or DCT coefficients: the concealment is linear, so it means the same in either):
// a copy of the nearest, or rec0 + (frame - f0) / (f0 - f1) * (rec0 - rec1) for two, or zero.
void conceal_frame(double* out, size_t n, uint32_t frame, const ConcealSources& sources,
                   const double* const* reconstructions);

} // namespace hdmc
