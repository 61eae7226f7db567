// Temporal prediction (paper section 2.5): which frames reference which (the prediction
// structures of Fig. 3) and how a prediction is formed from the references' reconstructions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hdmc.h"

namespace hdmc {

struct FramePlan {
    uint32_t index; // display index
    hdmc_frame_type type;
    uint32_t reference_count; // 0, 1 or 2
    uint32_t references[2];   // display indices; references[0] also selects eq. (2)'s k
};

// The frames of a structure in coding order. Every reference precedes its user.
// IPP: I, P...; with the first-order predictor P frames from the second on reference n-1 and n-2.
// IBP: anchors every b+1 frames and always at the last frame, each followed by the B frames
//   before it (references: previous anchor, this anchor).
// LTR: LTR frames every ltr_period frames (from the previous LTR), STR frames (from n-1).
// HMOCC: every frame after the first is an LTR frame predicted from n-1.
// BASE: every frame after the first is a P frame predicted from frame 0 (predictor ignored).
std::vector<FramePlan> plan_frames(hdmc_structure structure, uint32_t frame_count,
                                   uint32_t b_frames, uint32_t ltr_period,
                                   hdmc_predictor predictor);

// Forms the prediction of frame `index` of the given type from its references' reconstructions
// (each `length` doubles: positions in reordered axis order, or, in paper mode from version 4,
// DCT coefficients; the weights are the same, the DCT being linear).
//   no reference: zero; one: the reference itself (zero-order);
//   two, type B: bipred average, or linear interpolation by temporal distance;
//   two, other types: linear extrapolation through both references (first-order).
void predict_frame(double* out, size_t length, uint32_t index, hdmc_frame_type type,
                   uint32_t reference_count, const uint32_t* references,
                   const double* const* reconstructions, hdmc_bipred bipred);

} // namespace hdmc
