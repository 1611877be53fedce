#version 430
// The per-pixel temporal sum with displacement-interpolated shutters: for each pixel, the
// interpolated shutter q at its coefficients, evaluated τ by τ as the appendix B.2 pseudo code
// does (Q by bisection over Q⁻¹ = Σ c_i S_i⁻¹, binary searches with the search bounds carried
// between bisection steps and between consecutive τ), each weight applied at once to the frame
// of the ring buffer that holds input frame t + τ:
//     out = Σ_τ q(τ) · frame(t + τ)   (÷ e(q) when u_normalize).
// More than four shutters: the four largest coefficients, renormalized. One open shutter: q is
// that shutter exactly. Outside q's support Q is exactly 0 or 1.
// twin: src/temporal/interpolation.cpp and src/temporal/temporal_sum.cpp (exact method);
// driver: src/temporal/gpu_temporal_sum.cpp.
#include "common/grid.glsl"

layout(local_size_x = 16, local_size_y = 8) in;

layout(std430, binding = 0) readonly buffer Knots { float u_knots[]; };      // N × (W + 1): S_i(0…Τ+1)
layout(std430, binding = 1) readonly buffer Weights { float u_weights[]; };  // N × W: s_i(τ)
layout(std430, binding = 2) readonly buffer Info { float u_info[]; };        // N × 3: e(s_i), S_i⁻¹(0), S_i⁻¹(1)
layout(std430, binding = 3) readonly buffer Coefficients { float u_coef[]; };  // coefSize × N
layout(std430, binding = 4) readonly buffer Layers { int u_layer[]; };       // W: ring layer of frame t + τ
layout(binding = 0) uniform sampler2DArray u_frames;
layout(rgba32f, binding = 0) uniform writeonly image2D u_out;

uniform int u_n;           // shutters
uniform int u_w;           // window Τ + 1
uniform int u_iterations;  // bisection steps
uniform int u_shrink;      // search-space shrinking (0: naive)
uniform int u_normalize;
uniform ivec2 u_coefSize;  // the coefficient map: the frame's size, or half of it (2×2 aggregation)
uniform int u_aggregate;

// S_i⁻¹(z) over knots [lo, hi): returns u, writes the index found.
float inverseS(int i, float z, int lo, int hi, out int found) {
    int base = i * (u_w + 1);
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (!(z < u_knots[base + mid])) lo = mid + 1;
        else hi = mid;
    }
    found = lo;
    if (lo == 0) return 0.0;
    int last = u_w;  // Τ + 1
    if (lo > last) {
        int k = last;
        while (k > 0 && !(u_knots[base + k - 1] < 1.0)) --k;
        return float(k);
    }
    float vhi = u_knots[base + lo], vlo = u_knots[base + lo - 1];
    return float(lo - 1) + (z - vlo) / (vhi - vlo);
}

void main() {
    ivec2 p = invocationPixel();
    ivec2 size = imageSize(u_out);
    if (!insideImage(p, size)) return;
    ivec2 cp = u_aggregate != 0 ? p / 2 : p;
    int cbase = (cp.y * u_coefSize.x + cp.x) * u_n;

    // The (up to) four largest coefficients: shutter i is chosen when fewer than four others
    // rank before it (larger, or equal with a lower index), as the CPU's insertion does.
    float csum = 0.0;
    for (int i = 0; i < u_n; ++i) {
        float v = u_coef[cbase + i];
        int rank = 0;
        for (int j = 0; j < u_n; ++j) {
            float o = u_coef[cbase + j];
            if (o > v || (o == v && j < i)) ++rank;
        }
        if (rank < 4) csum += max(v, 0.0);
    }
    vec4 acc = vec4(0.0);
    if (csum <= 0.0) { imageStore(u_out, p, acc); return; }
    int idx[4];
    float c[4];
    int m = 0;
    float e = 0.0, openSum = 0.0;
    // Ascending shutter order, as the CPU visits them.
    for (int i = 0; i < u_n && m < 4; ++i) {
        float v = u_coef[cbase + i];
        int rank = 0;
        for (int j = 0; j < u_n; ++j) {
            float o = u_coef[cbase + j];
            if (o > v || (o == v && j < i)) ++rank;
        }
        if (rank >= 4) continue;
        float ci = max(u_coef[cbase + i], 0.0) / csum;
        if (ci <= 0.0) continue;
        float ei = u_info[3 * i];
        e += ci * ei;
        if (ei <= 0.0) continue;
        openSum += ci;
        idx[m] = i; c[m] = ci; ++m;
    }
    if (m == 0 || e <= 0.0) { imageStore(u_out, p, acc); return; }
    if (m == 1) {
        float scale = e / u_info[3 * idx[0]];
        for (int t = 0; t < u_w; ++t) {
            float q = u_weights[idx[0] * u_w + t] * scale;
            if (q != 0.0) acc += q * texelFetch(u_frames, ivec3(p, u_layer[t]), 0);
        }
    } else {
        for (int j = 0; j < m; ++j) c[j] = c[j] / openSum;
        float qStart = 0.0, qEnd = 0.0;
        for (int j = 0; j < m; ++j) {
            qStart += c[j] * u_info[3 * idx[j] + 1];
            qEnd += c[j] * u_info[3 * idx[j] + 2];
        }
        int searchEnd = u_w + 1;
        int boundsLo[4] = int[4](0, 0, 0, 0);
        int los[4], his[4], found[4];
        float Qprev = 0.0;
        for (int tau = 1; tau <= u_w; ++tau) {
            float Qtau;
            if (tau == u_w) {
                Qtau = 1.0;
            } else {
                for (int j = 0; j < m; ++j) { los[j] = u_shrink != 0 ? boundsLo[j] : 0; his[j] = searchEnd; }
                float zlo = 0.0, zhi = 1.0;
                for (int it = 0; it < u_iterations; ++it) {
                    float z = 0.5 * (zlo + zhi);
                    precise float val = 0.0;
                    for (int j = 0; j < m; ++j) {
                        int f;
                        float u = inverseS(idx[j], z, los[j], his[j], f);
                        precise float term = c[j] * u;
                        val = val + term;
                        found[j] = f;
                    }
                    if (val <= float(tau)) {
                        zlo = z;
                        if (u_shrink != 0) for (int j = 0; j < m; ++j) los[j] = found[j];
                    } else {
                        zhi = z;
                        if (u_shrink != 0) for (int j = 0; j < m; ++j) his[j] = min(found[j], searchEnd);
                    }
                }
                Qtau = 0.5 * (zlo + zhi);
                if (zlo == 0.0 && qStart > float(tau)) Qtau = 0.0;
                else if (zhi == 1.0 && qEnd <= float(tau)) Qtau = 1.0;
                if (u_shrink != 0) for (int j = 0; j < m; ++j) boundsLo[j] = los[j];
            }
            float q = (Qtau - Qprev) * e;
            if (q != 0.0) acc += q * texelFetch(u_frames, ivec3(p, u_layer[tau - 1]), 0);
            Qprev = Qtau;
        }
    }
    if (u_normalize != 0) acc /= e;
    imageStore(u_out, p, acc);
}
