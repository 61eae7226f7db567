// hdmc-view: everything that touches OpenGL for the mesh: buffers, the shader, the camera
// matrices, and the off-screen target that headless screenshots are read from.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "app_state.h"

namespace hdmc::view {

// Area-weighted vertex normals of a triangle mesh (normals: vertex_count * 3 floats).
void compute_normals(float* normals, const float* positions, size_t vertex_count,
                     const uint32_t* indices, size_t index_count);

struct DrawOptions {
    bool shaded = true;
    bool wireframe = false;
    bool heatmap = false;
    float heat_scale = 1.0f;
};

class Renderer {
  public:
    enum Slot { kDecoded = 0, kOriginal = 1 };

    bool init(std::string& error); // needs a current OpenGL 3.3 context
    void shutdown();

    // Sets the shared triangle list of both slots (and forgets their vertices).
    void set_topology(const std::vector<uint32_t>& indices, size_t vertex_count);
    // Uploads one frame into slot; normals are recomputed here from positions.
    // vertex_error may be null (all zero).
    void upload(Slot slot, const float* positions, const float* vertex_error);
    bool has_vertices(Slot slot) const { return meshes_[slot].filled; }

    void clear(int width, int height);
    // Draws slot into the viewport (x, y, w, h in framebuffer pixels, origin bottom left).
    void draw(Slot slot, int x, int y, int w, int h, const Camera& camera,
              const DrawOptions& options);

    // Off-screen target (multisampled when the driver can): draw between begin and read.
    bool begin_offscreen(int width, int height, std::string& error);
    // Resolves the off-screen target and returns its pixels, RGB, top row first.
    std::vector<unsigned char> read_offscreen();

  private:
    struct Mesh {
        unsigned vao = 0, positions = 0, normals = 0, errors = 0, elements = 0;
        bool filled = false;
    };
    Mesh meshes_[2];
    unsigned program_ = 0;
    int u_model_view_ = -1, u_projection_ = -1, u_mode_ = -1, u_lit_ = -1, u_base_color_ = -1,
        u_flat_color_ = -1, u_heat_scale_ = -1;
    std::vector<uint32_t> indices_;
    size_t vertex_count_ = 0;
    std::vector<float> normals_scratch_, zero_errors_;
    unsigned fbo_ = 0, color_rb_ = 0, depth_rb_ = 0, resolve_fbo_ = 0, resolve_rb_ = 0;
    int fbo_width_ = 0, fbo_height_ = 0;
};

} // namespace hdmc::view
