#version 430
// Motion PSF convolution: out(p) = Σ_d K(d) · in(p − d) over the kernel's non-zero taps, edge
// samples replicated, in float, in the CPU's order (kernel rows top to bottom, taps left to
// right in a row: acc = 0, acc = acc + w·x). `precise` keeps multiply and add unfused, as the
// CPU loop is.
// twin: src/motionblur/kernels.cpp convolve (motionblur/kernels.h); driver: motionblur/gpu_convolve.h.
#include "common/grid.glsl"

layout(local_size_x = 16, local_size_y = 8) in;

struct Tap {
    int dx;
    int dy;
    float w;
    int pad;
};
layout(std430, binding = 0) readonly buffer Taps { Tap u_taps[]; };
layout(binding = 0) uniform sampler2D u_src;
layout(rgba32f, binding = 0) uniform writeonly image2D u_out;
uniform int u_count;

void main() {
    ivec2 p = invocationPixel();
    ivec2 size = imageSize(u_out);
    if (!insideImage(p, size)) return;
    precise vec4 acc = vec4(0.0);
    for (int k = 0; k < u_count; ++k) {
        ivec2 q = clamp(p - ivec2(u_taps[k].dx, u_taps[k].dy), ivec2(0), size - 1);
        precise vec4 term = u_taps[k].w * texelFetch(u_src, q, 0);
        acc = acc + term;
    }
    imageStore(u_out, p, acc);
}
