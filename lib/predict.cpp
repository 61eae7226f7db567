#include "predict.h"

#include <cstring>

// Part of the reference chain every decoder must reproduce bit for bit (docs/FORMAT.md 5.2,
// 5.5): each product and sum is rounded on its own. The build passes -ffp-contract=off; this
// pragma keeps Clang from fusing multiply-adds even without it (GCC has no such pragma, hence
// the flag). tests/test_determinism.cpp fails if they are fused.
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif

namespace hdmc {

namespace {
FramePlan make(uint32_t index, hdmc_frame_type type, uint32_t r0 = 0, uint32_t r1 = 0,
               uint32_t count = 0) {
    return FramePlan{index, type, count, {r0, r1}};
}

// One reference, or two for the first-order predictor when the older one exists.
FramePlan predicted(uint32_t index, hdmc_frame_type type, uint32_t ref, bool has_older,
                    uint32_t older, hdmc_predictor predictor) {
    if (predictor == HDMC_PREDICTOR_FIRST_ORDER && has_older)
        return make(index, type, ref, older, 2);
    return make(index, type, ref, 0, 1);
}
} // namespace

std::vector<FramePlan> plan_frames(hdmc_structure structure, uint32_t frame_count,
                                   uint32_t b_frames, uint32_t ltr_period,
                                   hdmc_predictor predictor) {
    std::vector<FramePlan> plan;
    plan.reserve(frame_count);
    if (frame_count == 0) return plan;
    plan.push_back(make(0, HDMC_FRAME_I));
    switch (structure) {
    case HDMC_STRUCTURE_IPP:
        for (uint32_t n = 1; n < frame_count; ++n)
            plan.push_back(predicted(n, HDMC_FRAME_P, n - 1, n >= 2, n - 2, predictor));
        break;
    case HDMC_STRUCTURE_HMOCC:
        for (uint32_t n = 1; n < frame_count; ++n)
            plan.push_back(predicted(n, HDMC_FRAME_LTR, n - 1, n >= 2, n - 2, predictor));
        break;
    case HDMC_STRUCTURE_LTR:
        for (uint32_t n = 1; n < frame_count; ++n) {
            if (n % ltr_period == 0)
                plan.push_back(predicted(n, HDMC_FRAME_LTR, n - ltr_period, n >= 2 * ltr_period,
                                         n - 2 * ltr_period, predictor));
            else
                plan.push_back(predicted(n, HDMC_FRAME_STR, n - 1, n >= 2, n - 2, predictor));
        }
        break;
    case HDMC_STRUCTURE_BASE:
        for (uint32_t n = 1; n < frame_count; ++n)
            plan.push_back(make(n, HDMC_FRAME_P, 0, 0, 1));
        break;
    case HDMC_STRUCTURE_IBP: {
        uint32_t previous = 0, before_previous = 0;
        bool has_before = false;
        for (uint32_t anchor = 0; anchor + 1 < frame_count;) {
            uint32_t next = anchor + b_frames + 1;
            if (next >= frame_count) next = frame_count - 1;
            plan.push_back(
                predicted(next, HDMC_FRAME_P, previous, has_before, before_previous, predictor));
            for (uint32_t n = anchor + 1; n < next; ++n)
                plan.push_back(make(n, HDMC_FRAME_B, anchor, next, 2));
            before_previous = previous;
            has_before = true;
            previous = next;
            anchor = next;
        }
        break;
    }
    }
    return plan;
}

void predict_frame(double* out, size_t length, uint32_t index, hdmc_frame_type type,
                   uint32_t reference_count, const uint32_t* references,
                   const double* const* reconstructions, hdmc_bipred bipred) {
    if (reference_count == 0) {
        std::memset(out, 0, length * sizeof(double));
        return;
    }
    const double* a = reconstructions[0];
    if (reference_count == 1) {
        std::memcpy(out, a, length * sizeof(double));
        return;
    }
    const double* b = reconstructions[1];
    if (type == HDMC_FRAME_B && bipred == HDMC_BIPRED_AVERAGE) {
        for (size_t i = 0; i < length; ++i)
            out[i] = 0.5 * (a[i] + b[i]);
        return;
    }
    // a + w * (b - a): interpolation for B (b is the future reference), extrapolation through
    // the older reference b otherwise; w is a ratio of frame distances.
    double t0 = double(references[0]), t1 = double(references[1]);
    double w = (double(index) - t0) / (t1 - t0);
    for (size_t i = 0; i < length; ++i)
        out[i] = a[i] + w * (b[i] - a[i]);
}

} // namespace hdmc
