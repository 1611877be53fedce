#version 430 core
// The viewport's image quad: a rectangle in normalized device coordinates, drawn as a 4-vertex
// triangle strip without vertex buffers. v_uv is (0,0) at the image's first stored row (its top).
uniform vec4 u_rect;  // x0, y0 (top left), x1, y1 (bottom right) in NDC

out vec2 v_uv;

void main() {
    vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1));
    v_uv = corner;
    gl_Position = vec4(mix(u_rect.xy, u_rect.zw, corner), 0.0, 1.0);
}
