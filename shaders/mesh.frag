// Mesh fragment shader: lit surface, error heat map, or one flat colour (wireframe lines).

in vec3 v_position_view;
in vec3 v_normal_view;
in float v_error;

uniform int u_mode;          // 0: shaded, 1: heat map, 2: flat colour
uniform bool u_lit;          // shade modes 0 and 1 with the lights
uniform vec3 u_base_color;   // surface colour of mode 0
uniform vec4 u_flat_color;   // mode 2
uniform float u_heat_scale;  // error shown as the hottest colour

out vec4 o_color;

// Heat-map colours at 0, 1/4, 1/2, 3/4, 1; ui.cpp draws the legend from the same table.
vec3 heat(float t) {
    const vec3 stops[5] = vec3[5](vec3(0.19, 0.23, 0.60), vec3(0.12, 0.60, 0.85),
                                  vec3(0.30, 0.78, 0.40), vec3(0.98, 0.80, 0.18),
                                  vec3(0.85, 0.15, 0.12));
    float x = clamp(t, 0.0, 1.0) * 4.0;
    int i = min(int(x), 3);
    return mix(stops[i], stops[i + 1], x - float(i));
}

void main() {
    if (u_mode == 2) {
        o_color = u_flat_color;
        return;
    }
    vec3 base = u_mode == 1 ? heat(v_error / max(u_heat_scale, 1e-30)) : u_base_color;
    if (!u_lit) {
        o_color = vec4(base, 1.0);
        return;
    }
    // Normals are per vertex from the decoded triangles; a two-sided surface, so face the eye.
    vec3 n = normalize(v_normal_view);
    if (!gl_FrontFacing) n = -n;
    vec3 v = normalize(-v_position_view);
    vec3 key = normalize(vec3(0.45, 0.65, 0.6));
    float diffuse = 0.62 * max(dot(n, key), 0.0) + 0.30 * max(dot(n, v), 0.0);
    float specular = 0.22 * pow(max(dot(n, normalize(key + v)), 0.0), 40.0);
    // The heat map keeps most of its colour under the lights, so the legend still reads true.
    float ambient = u_mode == 1 ? 0.45 : 0.14;
    float light = ambient + (1.0 - ambient) * diffuse;
    o_color = vec4(base * light + vec3(specular) * (u_mode == 1 ? 0.4 : 1.0), 1.0);
}
