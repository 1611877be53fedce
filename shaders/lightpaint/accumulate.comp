#version 430
// Light-painting accumulation (twin of lightpaint::accumulate, src/lightpaint/accumulate.h):
//   acc(x, y) += Σ_{k < u_count} c_k(x) · L_k(x, y),  per channel (RGB; alpha untouched),
// in the order k = 0…u_count−1, L_k the layers of a half-float texture array, c_k(x) the
// per-column coefficients (person-aware weights depend on the column only).
layout(local_size_x = 16, local_size_y = 16) in;

layout(binding = 0) uniform sampler2DArray u_lights;
layout(binding = 0, rgba32f) uniform image2D u_acc;
layout(std430, binding = 0) readonly buffer Coeffs { vec4 c[]; } u_coeffs;  // [k * width + x]

uniform int u_count;
uniform int u_width;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(u_acc);
    if (p.x >= size.x || p.y >= size.y) return;
    precise vec4 acc = imageLoad(u_acc, p);
    for (int k = 0; k < u_count; ++k) {
        vec3 l = texelFetch(u_lights, ivec3(p, k), 0).rgb;
        vec3 c = u_coeffs.c[k * u_width + p.x].rgb;
        precise vec3 t = c * l;
        acc.rgb = acc.rgb + t;
    }
    imageStore(u_acc, p, acc);
}
