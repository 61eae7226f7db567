// Mesh vertex shader. The renderer prepends the one `#version 330 core` line all shaders share.

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal; // recomputed from the decoded positions every frame
layout(location = 2) in float a_error; // Euclidean error of the vertex vs the original

uniform mat4 u_model_view; // rigid: its 3x3 part also transforms normals
uniform mat4 u_projection;

out vec3 v_position_view;
out vec3 v_normal_view;
out float v_error;

void main() {
    vec4 p = u_model_view * vec4(a_position, 1.0);
    v_position_view = p.xyz;
    v_normal_view = mat3(u_model_view) * a_normal;
    v_error = a_error;
    gl_Position = u_projection * p;
}
