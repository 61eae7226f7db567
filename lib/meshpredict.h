// Mode 1 (best): connectivity-guided neighbour prediction of the temporal residual, replacing
// the paper's 1D DCT (docs/FORMAT.md, "Mode 1 (best): neighbour prediction").
//
// Vertices are visited in a breadth-first order computed from the triangle connectivity with
// integers only. Each vertex's residual (per axis) is predicted by the mean of the decoded
// residuals of its already-visited neighbours (version 3: blended with parallelograms,
// FORMAT.md 5.8), and the prediction error is quantized in closed loop. The quantization
// indices are laid out x of all vertices in visit order, then y, then z, for the frame codec.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hdmc {

struct MeshPredictor {
    uint32_t vertex_count = 0;
    std::vector<uint32_t> order; // visit rank -> vertex
    std::vector<uint32_t> start; // visit rank -> first entry in before_rank (vertex_count + 1)
    // Per rank: the ranks of the neighbours visited earlier, in ascending vertex index (the
    // summation order). Ranks rather than vertices: the predictor works in visit order, so
    // that neighbours are close in memory.
    std::vector<uint32_t> before_rank;
    // Per rank: its first kPadded entries of before_rank, padded with vertex_count (a rank that
    // reads as zero in the context decoder's table), so that its hot loop runs a fixed number of
    // times instead of mispredicting its exit on the varying neighbour count.
    static constexpr uint32_t kPadded = 4;
    std::vector<uint32_t> before_padded; // kPadded * vertex_count
    // Per rank: parallelograms (a, b, c) completing the vertex across the edge (a, b) of an
    // earlier triangle (a, b, c), all three visited earlier; prediction a + b - c. As ranks.
    std::vector<uint32_t> para_start; // vertex_count + 1
    std::vector<uint32_t> para;       // 3 ranks per parallelogram
    // Version 3 (HDMC_TOOL_PARALLELOGRAMS): the neighbour mean blended with the parallelograms;
    // otherwise the neighbour mean alone.
    bool blend = false;
    bool active() const { return vertex_count != 0; }
};

// Builds the predictor from triangle_count * 3 indices (each < vertex_count, vertex_count >= 1)
// in time O(V + T log T) whatever the valences or repeated triangles; before_rank and para then
// hold at most 3 T entries each, so mesh_forward and mesh_inverse cost O(V + T) per frame.
// Throws std::bad_alloc when memory runs out.
void build_mesh_predictor(MeshPredictor& m, const uint32_t* indices, size_t triangle_count,
                          uint32_t vertex_count);

// Encoder: residual (axis-reordered, 3 * V doubles, vertex-indexed) -> indices q (3 * V, axis
// then visit rank). deadzone: the rounding offset in [0, 0.5] (quantize_deadzone). scratch: 3 * V
// doubles (receives the decoded residual). Returns false when an index would reach 2^62 (see
// quantize).
bool mesh_forward(const MeshPredictor& m, int64_t* q, const double* residual, double step,
                  double deadzone, double* scratch);

// Decoder (and the encoder's reconstruction): indices q -> decoded residual (axis-reordered,
// vertex-indexed, 3 * V doubles).
void mesh_inverse(const MeshPredictor& m, double* residual, const int64_t* q, double step);

} // namespace hdmc
