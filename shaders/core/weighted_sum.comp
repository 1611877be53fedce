#version 430
// Weighted sum of K frames: out(x) = Σ_k w_k · frame_{layer_k}(x), per channel, in float, in the
// order k = 0…K−1 (acc = w_0·x_0, then acc = acc + w_k·x_k). `precise` keeps the compiler from
// fusing the multiply and the add, as the CPU twin is built without FMA contraction.
// twin: src/core/image/weighted_sum.cpp (core/image/weighted_sum.h); driver: gpu/weighted_sum.h.
//
// Defines: TL_OUT_FORMAT, the output image's format (rgba32f or rgba16f).
#include "common/grid.glsl"

#ifndef TL_OUT_FORMAT
#define TL_OUT_FORMAT rgba32f
#endif

layout(local_size_x = 16, local_size_y = 8) in;

struct Term {
    int layer;
    float weight;
};
layout(std430, binding = 0) readonly buffer Terms { Term u_terms[]; };
layout(binding = 0) uniform sampler2DArray u_frames;  // integers are normalized to 0…1 by GL
layout(TL_OUT_FORMAT, binding = 0) uniform writeonly image2D u_out;
uniform int u_count;

void main() {
    ivec2 p = invocationPixel();
    if (!insideImage(p, imageSize(u_out))) return;
    precise vec4 acc = u_terms[0].weight * texelFetch(u_frames, ivec3(p, u_terms[0].layer), 0);
    for (int k = 1; k < u_count; ++k) {
        precise vec4 term = u_terms[k].weight * texelFetch(u_frames, ivec3(p, u_terms[k].layer), 0);
        acc = acc + term;
    }
    imageStore(u_out, p, acc);
}
