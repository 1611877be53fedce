#version 430
// The coarse-to-fine shutter diffusion pass of the dissertation, section 4.3.4 (Fig. 4.6), one
// stage per dispatch; RGBA float throughout (fewer channels: the rest are zeros).
// twin: src/solvers/multigrid.cpp (shutterDiffusionPass; solvers/diffusion.h); driver:
// solvers/gpu/diffusion.h. The arithmetic follows the CPU step for step (`precise` keeps the
// compiler from fusing or reordering it); only GLSL's division (2.5 ulp) differs.
//
// A level above the finest holds a flag image (r = 1 where the cell carries a constraint), the
// four directional influences (a 4-layer array: what the cell emits towards -x, +x, -y, +y) and
// two value images for Jacobi. Defines: TL_STAGE, one of the TL_* stages below.
#include "common/grid.glsl"

#define TL_DOWN_FIRST 0       // level 0 (mask, values) -> level 1
#define TL_DOWN 1             // level l -> level l + 1
#define TL_JACOBI_COARSE 2    // one Jacobi iteration on a coarse level: src -> dst
#define TL_UPSAMPLE_COARSE 3  // free cells of level l take their parent's value
#define TL_UPSAMPLE_FINE 4    // level 0: the constraint, else the parent's value (or 0)
#define TL_JACOBI_FINE 5      // one Jacobi iteration on level 0: src -> dst

#ifndef TL_STAGE
#define TL_STAGE TL_JACOBI_FINE
#endif

#define LEFT 0
#define RIGHT 1
#define TOP 2
#define BOTTOM 3

layout(local_size_x = 16, local_size_y = 8) in;

// ---- the parent level, for the upsampling stages ------------------------------------------
#if TL_STAGE == TL_UPSAMPLE_COARSE || TL_STAGE == TL_UPSAMPLE_FINE
layout(rgba8, binding = 0) uniform readonly image2D u_parentFlag;
layout(rgba32f, binding = 1) uniform readonly image2DArray u_parentInfl;
layout(rgba32f, binding = 2) uniform readonly image2D u_parentA;

// The value a free cell starts from: its parent's, or, under a constraint block, the mean of the
// two influences the block emits towards the cell's corner.
vec4 parentValue(ivec2 p) {
    ivec2 pc = p / 2;
    if (imageLoad(u_parentFlag, pc).r < 0.5) return imageLoad(u_parentA, pc);
    precise vec4 h = imageLoad(u_parentInfl, ivec3(pc, (p.x & 1) != 0 ? RIGHT : LEFT));
    precise vec4 v = imageLoad(u_parentInfl, ivec3(pc, (p.y & 1) != 0 ? BOTTOM : TOP));
    precise vec4 m = 0.5 * (h + v);
    return m;
}
#endif

#if TL_STAGE == TL_DOWN_FIRST || TL_STAGE == TL_DOWN
#if TL_STAGE == TL_DOWN_FIRST
layout(rgba8, binding = 0) uniform readonly image2D u_fineMask;
layout(rgba32f, binding = 1) uniform readonly image2D u_fineValues;
bool has(ivec2 q) { return insideImage(q, imageSize(u_fineMask)) && imageLoad(u_fineMask, q).r > 0.5; }
vec4 emitted(ivec2 q, int dir) { return imageLoad(u_fineValues, q); }
#else
layout(rgba8, binding = 0) uniform readonly image2D u_fineFlag;
layout(rgba32f, binding = 1) uniform readonly image2DArray u_fineInfl;
bool has(ivec2 q) { return insideImage(q, imageSize(u_fineFlag)) && imageLoad(u_fineFlag, q).r > 0.5; }
vec4 emitted(ivec2 q, int dir) { return imageLoad(u_fineInfl, ivec3(q, dir)); }
#endif
layout(rgba8, binding = 2) uniform writeonly image2D u_flag;
layout(rgba32f, binding = 3) uniform writeonly image2DArray u_infl;
layout(rgba32f, binding = 4) uniform writeonly image2D u_a;
layout(rgba32f, binding = 5) uniform writeonly image2D u_b;

// Fig. 4.6's rule for one direction: each of the two rows (columns) facing the edge gives its
// near constraint with weight 1, else its far one with weight 0.5; the weighted mean.
vec4 influence(ivec2 nearA, ivec2 farA, ivec2 nearB, ivec2 farB, int dir) {
    bool hnA = has(nearA), hfA = has(farA), hnB = has(nearB), hfB = has(farB);
    float wa = hnA ? 1.0 : (hfA ? 0.5 : 0.0);
    float wb = hnB ? 1.0 : (hfB ? 0.5 : 0.0);
    precise float inv = 1.0 / (wa + wb);
    precise vec4 va = vec4(0.0), vb = vec4(0.0);
    if (hnA || hfA) va = wa * emitted(hnA ? nearA : farA, dir);
    if (hnB || hfB) vb = wb * emitted(hnB ? nearB : farB, dir);
    precise vec4 r = (va + vb) * inv;
    return r;
}

void main() {
    ivec2 p = invocationPixel();
    if (!insideImage(p, imageSize(u_a))) return;
    ivec2 q00 = 2 * p, q10 = q00 + ivec2(1, 0), q01 = q00 + ivec2(0, 1), q11 = q00 + ivec2(1, 1);
    if (!(has(q00) || has(q10) || has(q01) || has(q11))) {
        imageStore(u_flag, p, vec4(0.0));
        imageStore(u_a, p, vec4(0.0));
        imageStore(u_b, p, vec4(0.0));
        return;
    }
    precise vec4 il = influence(q00, q10, q01, q11, LEFT);
    precise vec4 ir = influence(q10, q00, q11, q01, RIGHT);
    precise vec4 it = influence(q00, q01, q10, q11, TOP);
    precise vec4 ib = influence(q01, q00, q11, q10, BOTTOM);
    imageStore(u_flag, p, vec4(1.0));
    imageStore(u_infl, ivec3(p, LEFT), il);
    imageStore(u_infl, ivec3(p, RIGHT), ir);
    imageStore(u_infl, ivec3(p, TOP), it);
    imageStore(u_infl, ivec3(p, BOTTOM), ib);
    precise vec4 m = 0.25 * (((il + ir) + it) + ib);
    imageStore(u_a, p, m);
    imageStore(u_b, p, m);
}
#endif

#if TL_STAGE == TL_JACOBI_COARSE
layout(rgba8, binding = 0) uniform readonly image2D u_flag;
layout(rgba32f, binding = 1) uniform readonly image2DArray u_infl;
layout(rgba32f, binding = 2) uniform readonly image2D u_src;
layout(rgba32f, binding = 3) uniform writeonly image2D u_dst;

// What neighbour q shows a cell: its influence facing the cell if it is a constraint, else its value.
vec4 shown(ivec2 q, int dir) {
    return imageLoad(u_flag, q).r > 0.5 ? imageLoad(u_infl, ivec3(q, dir)) : imageLoad(u_src, q);
}

void main() {
    ivec2 p = invocationPixel();
    ivec2 size = imageSize(u_src);
    if (!insideImage(p, size)) return;
    vec4 self = imageLoad(u_src, p);
    if (imageLoad(u_flag, p).r > 0.5) {
        imageStore(u_dst, p, self);
        return;
    }
    vec4 l = p.x > 0 ? shown(p - ivec2(1, 0), RIGHT) : self;
    vec4 r = p.x < size.x - 1 ? shown(p + ivec2(1, 0), LEFT) : self;
    vec4 t = p.y > 0 ? shown(p - ivec2(0, 1), BOTTOM) : self;
    vec4 b = p.y < size.y - 1 ? shown(p + ivec2(0, 1), TOP) : self;
    precise vec4 v = 0.25 * ((l + r) + (t + b));
    imageStore(u_dst, p, v);
}
#endif

#if TL_STAGE == TL_UPSAMPLE_COARSE
layout(rgba8, binding = 3) uniform readonly image2D u_flag;
layout(rgba32f, binding = 4) uniform writeonly image2D u_a;

void main() {
    ivec2 p = invocationPixel();
    if (!insideImage(p, imageSize(u_a))) return;
    if (imageLoad(u_flag, p).r > 0.5) return;  // a constraint block keeps its mean influence
    imageStore(u_a, p, parentValue(p));
}
#endif

#if TL_STAGE == TL_UPSAMPLE_FINE
layout(rgba8, binding = 3) uniform readonly image2D u_mask;
layout(rgba32f, binding = 4) uniform readonly image2D u_values;
layout(rgba32f, binding = 5) uniform writeonly image2D u_out;
uniform int u_hasParent;

void main() {
    ivec2 p = invocationPixel();
    if (!insideImage(p, imageSize(u_out))) return;
    vec4 v;
    if (imageLoad(u_mask, p).r > 0.5)
        v = imageLoad(u_values, p);
    else
        v = u_hasParent != 0 ? parentValue(p) : vec4(0.0);
    imageStore(u_out, p, v);
}
#endif

#if TL_STAGE == TL_JACOBI_FINE
layout(rgba8, binding = 3) uniform readonly image2D u_mask;
layout(rgba32f, binding = 4) uniform readonly image2D u_src;
layout(rgba32f, binding = 5) uniform writeonly image2D u_dst;

void main() {
    ivec2 p = invocationPixel();
    ivec2 size = imageSize(u_src);
    if (!insideImage(p, size)) return;
    vec4 self = imageLoad(u_src, p);
    if (imageLoad(u_mask, p).r > 0.5) {
        imageStore(u_dst, p, self);
        return;
    }
    // Outside the image, a pixel reads as itself (zero flux).
    vec4 l = imageLoad(u_src, ivec2(max(p.x - 1, 0), p.y));
    vec4 r = imageLoad(u_src, ivec2(min(p.x + 1, size.x - 1), p.y));
    vec4 t = imageLoad(u_src, ivec2(p.x, max(p.y - 1, 0)));
    vec4 b = imageLoad(u_src, ivec2(p.x, min(p.y + 1, size.y - 1)));
    precise vec4 v = 0.25 * ((l + r) + (t + b));
    imageStore(u_dst, p, v);
}
#endif
