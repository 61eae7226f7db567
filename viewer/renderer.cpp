// hdmc-view: the OpenGL side (see renderer.h).

#include "renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "gl.h"
#include "shaders_embedded.h" // generated from shaders/ by shaders/embed.cmake

namespace hdmc::view {

namespace {

// The one version line every shader of the viewer is compiled with.
const char* kGlslVersion = "#version 330 core\n";

unsigned compile(GLenum type, const char* source, const char* name, std::string& error) {
    unsigned shader = glCreateShader(type);
    const char* parts[2] = {kGlslVersion, source};
    glShaderSource(shader, 2, parts, nullptr);
    glCompileShader(shader);
    int ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048] = {0};
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        error = std::string(name) + ": " + log;
        glDeleteShader(shader);
        return 0;
    }
    return shader;
}

glm::mat4 view_matrix(const Camera& c) {
    glm::vec3 target(c.target[0], c.target[1], c.target[2]);
    glm::vec3 dir(std::cos(c.pitch) * std::sin(c.yaw), std::sin(c.pitch),
                  std::cos(c.pitch) * std::cos(c.yaw));
    return glm::lookAt(target + dir * c.distance, target, glm::vec3(0, 1, 0));
}

} // namespace

void compute_normals(float* normals, const float* p, size_t vertex_count, const uint32_t* indices,
                     size_t index_count) {
    std::memset(normals, 0, vertex_count * 3 * sizeof(float));
    for (size_t t = 0; t + 2 < index_count; t += 3) {
        const uint32_t a = indices[t], b = indices[t + 1], c = indices[t + 2];
        const float* pa = p + a * 3;
        const float* pb = p + b * 3;
        const float* pc = p + c * 3;
        float u[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
        float v[3] = {pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]};
        // The cross product's length is twice the area: larger faces weigh more.
        float n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                      u[0] * v[1] - u[1] * v[0]};
        for (uint32_t i : {a, b, c})
            for (int k = 0; k < 3; ++k)
                normals[i * 3 + k] += n[k];
    }
    for (size_t i = 0; i < vertex_count; ++i) {
        float* n = normals + i * 3;
        float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len > 0) {
            n[0] /= len, n[1] /= len, n[2] /= len;
        } else {
            n[0] = 0, n[1] = 1, n[2] = 0; // isolated or degenerate vertex
        }
    }
}

bool Renderer::init(std::string& error) {
    unsigned vs = compile(GL_VERTEX_SHADER, kShader_mesh_vert, "shaders/mesh.vert", error);
    if (!vs) return false;
    unsigned fs = compile(GL_FRAGMENT_SHADER, kShader_mesh_frag, "shaders/mesh.frag", error);
    if (!fs) {
        glDeleteShader(vs);
        return false;
    }
    program_ = glCreateProgram();
    glAttachShader(program_, vs);
    glAttachShader(program_, fs);
    glLinkProgram(program_);
    glDeleteShader(vs);
    glDeleteShader(fs);
    int ok = 0;
    glGetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048] = {0};
        glGetProgramInfoLog(program_, sizeof log, nullptr, log);
        error = std::string("linking the mesh shaders: ") + log;
        return false;
    }
    u_model_view_ = glGetUniformLocation(program_, "u_model_view");
    u_projection_ = glGetUniformLocation(program_, "u_projection");
    u_mode_ = glGetUniformLocation(program_, "u_mode");
    u_lit_ = glGetUniformLocation(program_, "u_lit");
    u_base_color_ = glGetUniformLocation(program_, "u_base_color");
    u_flat_color_ = glGetUniformLocation(program_, "u_flat_color");
    u_heat_scale_ = glGetUniformLocation(program_, "u_heat_scale");

    for (Mesh& m : meshes_) {
        glGenVertexArrays(1, &m.vao);
        glGenBuffers(1, &m.positions);
        glGenBuffers(1, &m.normals);
        glGenBuffers(1, &m.errors);
        glGenBuffers(1, &m.elements);
        glBindVertexArray(m.vao);
        glBindBuffer(GL_ARRAY_BUFFER, m.positions);
        glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
        glEnableVertexAttribArray(0);
        glBindBuffer(GL_ARRAY_BUFFER, m.normals);
        glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
        glEnableVertexAttribArray(1);
        glBindBuffer(GL_ARRAY_BUFFER, m.errors);
        glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, 0, nullptr);
        glEnableVertexAttribArray(2);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.elements); // recorded in the VAO
        glBindVertexArray(0);
    }
    return true;
}

void Renderer::shutdown() {
    for (Mesh& m : meshes_) {
        glDeleteVertexArrays(1, &m.vao);
        unsigned buffers[4] = {m.positions, m.normals, m.errors, m.elements};
        glDeleteBuffers(4, buffers);
        m = Mesh{};
    }
    if (program_) glDeleteProgram(program_);
    program_ = 0;
    unsigned fbos[2] = {fbo_, resolve_fbo_}, rbs[3] = {color_rb_, depth_rb_, resolve_rb_};
    glDeleteFramebuffers(2, fbos);
    glDeleteRenderbuffers(3, rbs);
    fbo_ = resolve_fbo_ = color_rb_ = depth_rb_ = resolve_rb_ = 0;
}

void Renderer::set_topology(const std::vector<uint32_t>& indices, size_t vertex_count) {
    indices_ = indices;
    vertex_count_ = vertex_count;
    zero_errors_.assign(vertex_count, 0.0f);
    normals_scratch_.resize(vertex_count * 3);
    for (Mesh& m : meshes_) {
        glBindVertexArray(m.vao);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size() * sizeof(uint32_t), indices.data(),
                     GL_STATIC_DRAW);
        glBindVertexArray(0);
        m.filled = false;
    }
}

void Renderer::upload(Slot slot, const float* positions, const float* vertex_error) {
    Mesh& m = meshes_[slot];
    compute_normals(normals_scratch_.data(), positions, vertex_count_, indices_.data(),
                    indices_.size());
    const size_t bytes3 = vertex_count_ * 3 * sizeof(float);
    glBindBuffer(GL_ARRAY_BUFFER, m.positions);
    glBufferData(GL_ARRAY_BUFFER, bytes3, positions, GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, m.normals);
    glBufferData(GL_ARRAY_BUFFER, bytes3, normals_scratch_.data(), GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, m.errors);
    glBufferData(GL_ARRAY_BUFFER, vertex_count_ * sizeof(float),
                 vertex_error ? vertex_error : zero_errors_.data(), GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    m.filled = true;
}

void Renderer::clear(int width, int height) {
    glViewport(0, 0, width, height);
    glDisable(GL_SCISSOR_TEST);
    glClearColor(0.15f, 0.16f, 0.19f, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void Renderer::draw(Slot slot, int x, int y, int w, int h, const Camera& camera,
                    const DrawOptions& options) {
    const Mesh& m = meshes_[slot];
    if (!m.filled || w <= 0 || h <= 0 || indices_.empty()) return;
    glViewport(x, y, w, h);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDisable(GL_CULL_FACE); // meshes need not be closed or consistently wound
    glDisable(GL_BLEND);

    const float r = std::max(camera.scene_radius, 1e-6f);
    const float near_plane = std::max(camera.distance - 2.0f * r, camera.distance * 0.01f);
    const float far_plane = camera.distance + 2.0f * r;
    // In a viewport taller than wide, widen the vertical angle so the fitted sphere still fits
    // across (the side-by-side halves are).
    const float aspect = float(w) / float(h);
    float fov = camera.fov_y;
    if (aspect < 1.0f) fov = 2.0f * std::atan(std::tan(fov * 0.5f) / aspect);
    glm::mat4 projection = glm::perspective(fov, aspect, near_plane, far_plane);
    glm::mat4 model_view = view_matrix(camera);

    glUseProgram(program_);
    glUniformMatrix4fv(u_model_view_, 1, GL_FALSE, glm::value_ptr(model_view));
    glUniformMatrix4fv(u_projection_, 1, GL_FALSE, glm::value_ptr(projection));
    glUniform3f(u_base_color_, 0.78f, 0.74f, 0.66f);
    glUniform1f(u_heat_scale_, options.heat_scale);
    glBindVertexArray(m.vao);
    const GLsizei count = GLsizei(indices_.size());

    // Surface, pushed back a little so the wireframe lines on it win the depth test.
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 1.0f);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    glUniform1i(u_mode_, options.heatmap ? 1 : (options.shaded ? 0 : 2));
    glUniform1i(u_lit_, options.shaded ? 1 : 0);
    glUniform4f(u_flat_color_, 0.42f, 0.44f, 0.48f, 1.0f); // neither shaded nor heat map
    if (options.shaded || options.heatmap || !options.wireframe)
        glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
    glDisable(GL_POLYGON_OFFSET_FILL);

    if (options.wireframe) {
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
        glUniform1i(u_mode_, 2);
        bool on_surface = options.shaded || options.heatmap;
        if (on_surface)
            glUniform4f(u_flat_color_, 0.05f, 0.05f, 0.07f, 0.55f);
        else
            glUniform4f(u_flat_color_, 0.85f, 0.87f, 0.9f, 0.9f);
        glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
        glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
        glDisable(GL_BLEND);
    }
    glBindVertexArray(0);
    glUseProgram(0);
    glDisable(GL_DEPTH_TEST);
}

bool Renderer::begin_offscreen(int width, int height, std::string& error) {
    if (!fbo_ || width != fbo_width_ || height != fbo_height_) {
        unsigned fbos[2] = {fbo_, resolve_fbo_}, rbs[3] = {color_rb_, depth_rb_, resolve_rb_};
        glDeleteFramebuffers(2, fbos);
        glDeleteRenderbuffers(3, rbs);
        int max_samples = 0;
        glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
        // Try 4x multisampling first (smoother screenshots), then none.
        for (int samples : {std::min(4, max_samples), 0}) {
            glGenFramebuffers(1, &fbo_);
            glGenRenderbuffers(1, &color_rb_);
            glGenRenderbuffers(1, &depth_rb_);
            glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
            glBindRenderbuffer(GL_RENDERBUFFER, color_rb_);
            glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, width, height);
            glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                      color_rb_);
            glBindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
            glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH24_STENCIL8, width,
                                             height);
            glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                      depth_rb_);
            if (glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE) break;
            glDeleteFramebuffers(1, &fbo_);
            glDeleteRenderbuffers(1, &color_rb_);
            glDeleteRenderbuffers(1, &depth_rb_);
            fbo_ = color_rb_ = depth_rb_ = 0;
        }
        if (!fbo_) {
            error = "cannot create an off-screen framebuffer of " + std::to_string(width) + "x" +
                    std::to_string(height);
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            return false;
        }
        glGenFramebuffers(1, &resolve_fbo_);
        glGenRenderbuffers(1, &resolve_rb_);
        glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
        glBindRenderbuffer(GL_RENDERBUFFER, resolve_rb_);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                  resolve_rb_);
        glBindRenderbuffer(GL_RENDERBUFFER, 0);
        fbo_width_ = width;
        fbo_height_ = height;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    return true;
}

std::vector<unsigned char> Renderer::read_offscreen() {
    const int w = fbo_width_, h = fbo_height_;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
    std::vector<unsigned char> rows(size_t(w) * h * 3), out(rows.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    for (int y = 0; y < h; ++y) // GL's first row is the bottom one
        std::memcpy(&out[size_t(y) * w * 3], &rows[size_t(h - 1 - y) * w * 3], size_t(w) * 3);
    return out;
}

} // namespace hdmc::view
