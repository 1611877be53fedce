#include "temporal/interpolation.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace tl::temporal {

Accumulation accumulate(const ShutterFunction& s) {
    Accumulation a;
    a.exposure = s.exposure();
    const int n = s.window();
    a.knots.assign(static_cast<std::size_t>(n + 1), 0.f);  // S(0…Τ+1), Τ+1 = n
    if (a.exposure <= 0.0) return a;
    double run = 0.0;
    for (int k = 0; k < n; ++k) {
        run += s.weights[static_cast<std::size_t>(k)];
        a.knots[static_cast<std::size_t>(k + 1)] = static_cast<float>(run / a.exposure);
    }
    a.knots[static_cast<std::size_t>(n)] = 1.f;  // S(Τ+1) = 1 exactly, whatever the sum's rounding
    return a;
}

std::uint64_t& ShutterSet::searchSteps() {
    thread_local std::uint64_t steps = 0;
    return steps;
}

InverseValue inverseAccumulation(std::span<const float> S, float z, int lo, int hi) {
    // First index with S[idx] > z in [lo, hi); hi may be S.size() (past the end).
    std::uint64_t& steps = ShutterSet::searchSteps();
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        ++steps;
        if (!(z < S[static_cast<std::size_t>(mid)])) lo = mid + 1;
        else hi = mid;
    }
    if (lo == 0) return {0.f, 0};
    const int last = static_cast<int>(S.size()) - 1;  // Τ+1
    if (lo > last) {  // z ≥ 1: the end of the support, the first knot that reaches 1
        int k = last;
        while (k > 0 && !(S[static_cast<std::size_t>(k - 1)] < 1.f)) --k;
        return {static_cast<float>(k), lo};
    }
    float vhi = S[static_cast<std::size_t>(lo)], vlo = S[static_cast<std::size_t>(lo - 1)];
    return {static_cast<float>(lo - 1) + (z - vlo) / (vhi - vlo), lo};
}

ShutterSet::ShutterSet(std::span<const ShutterFunction> shutters) : m_shutters(shutters.begin(), shutters.end()) {
    m_window = m_shutters.empty() ? 0 : m_shutters[0].window();
    for (const auto& s : m_shutters) {
        assert(s.window() == m_window);
        m_acc.push_back(accumulate(s));
        const auto& S = m_acc.back().knots;
        m_start.push_back(inverseAccumulation(S, 0.f, 0, static_cast<int>(S.size())).u);
        m_end.push_back(inverseAccumulation(S, 1.f, 0, static_cast<int>(S.size())).u);
    }
    // Spread of the open shutters' quantiles, sampled finely (piecewise linear: the knots' z).
    std::vector<float> zs;
    for (const auto& a : m_acc)
        if (!a.closed()) zs.insert(zs.end(), a.knots.begin(), a.knots.end());
    std::sort(zs.begin(), zs.end());
    zs.erase(std::unique(zs.begin(), zs.end()), zs.end());
    double d = 0.0;
    for (float z : zs) {
        for (float zz : {z, std::nextafter(z, 2.f)}) {
            if (zz > 1.f) continue;
            double mn = 1e30, mx = -1e30;
            for (const auto& a : m_acc) {
                if (a.closed()) continue;
                double u = inverseAccumulation(a.knots, zz, 0, static_cast<int>(a.knots.size())).u;
                mn = std::min(mn, u);
                mx = std::max(mx, u);
            }
            if (mx >= mn) d = std::max(d, mx - mn);
        }
    }
    m_spread = d;
}

double ShutterSet::inverseQ(std::span<const float> c, float z) const {
    double r = 0.0;
    for (int i = 0; i < count(); ++i) {
        if (c[static_cast<std::size_t>(i)] <= 0.f || m_acc[static_cast<std::size_t>(i)].closed()) continue;
        const auto& S = m_acc[static_cast<std::size_t>(i)].knots;
        r += c[static_cast<std::size_t>(i)] * inverseAccumulation(S, z, 0, static_cast<int>(S.size())).u;
    }
    return r;
}

float ShutterSet::evaluateQ(std::span<const float> c, float u, int iterations) const {
    float lo = 0.f, hi = 1.f;
    for (int j = 0; j < iterations; ++j) {
        float z = 0.5f * (lo + hi);
        if (inverseQ(c, z) <= u) lo = z;
        else hi = z;
    }
    if (lo == 0.f && inverseQ(c, 0.f) > u) return 0.f;
    if (hi == 1.f && inverseQ(c, 1.f) <= u) return 1.f;
    return 0.5f * (lo + hi);
}

namespace {
constexpr int kMaxShutters = 64;
}

double ShutterSet::interpolate(std::span<const float> cIn, std::span<float> q, const InterpolationParams& p) const {
    const int n = count();
    const int W = m_window;
    std::fill(q.begin(), q.end(), 0.f);
    // e(q), open shutters and their renormalized coefficients.
    double csum = 0.0;
    for (int i = 0; i < n; ++i) csum += std::max(cIn[static_cast<std::size_t>(i)], 0.f);
    if (csum <= 0.0) return 0.0;
    double e = 0.0, openSum = 0.0;
    int idx[kMaxShutters];
    float c[kMaxShutters];
    int m = 0;
    for (int i = 0; i < n; ++i) {
        double ci = std::max(cIn[static_cast<std::size_t>(i)], 0.f) / csum;
        if (ci <= 0.0) continue;
        e += ci * m_acc[static_cast<std::size_t>(i)].exposure;
        if (m_acc[static_cast<std::size_t>(i)].closed()) continue;
        openSum += ci;
        if (m < kMaxShutters) { idx[m] = i; c[m] = static_cast<float>(ci); ++m; }
    }
    if (m == 0 || e <= 0.0) return 0.0;
    if (m == 1) {  // one open shutter: q is it, exactly (scaled by the closed ones' share)
        const auto& s = m_shutters[static_cast<std::size_t>(idx[0])];
        const double scale = e / m_acc[static_cast<std::size_t>(idx[0])].exposure;
        for (int k = 0; k < W; ++k)
            q[static_cast<std::size_t>(k)] =
                scale == 1.0 ? s.weights[static_cast<std::size_t>(k)] : static_cast<float>(s.weights[static_cast<std::size_t>(k)] * scale);
        return e;
    }
    for (int j = 0; j < m; ++j) c[j] = static_cast<float>(c[j] / openSum);

    const int last = W + 1;           // knots 0…Τ+1: the index one past is W + 1
    float qStart = 0.f, qEnd = 0.f;  // Q⁻¹(0) and Q⁻¹(1): where q's support starts and ends
    for (int j = 0; j < m; ++j) {
        qStart += c[j] * static_cast<float>(m_start[static_cast<std::size_t>(idx[j])]);
        qEnd += c[j] * static_cast<float>(m_end[static_cast<std::size_t>(idx[j])]);
    }
    int boundsLo[kMaxShutters], los[kMaxShutters], his[kMaxShutters], found[kMaxShutters];
    for (int j = 0; j < m; ++j) boundsLo[j] = 0;
    float Qprev = 0.f;  // Q(0) = 0
    const std::size_t searchEnd = static_cast<std::size_t>(last);
    for (int tau = 1; tau <= W; ++tau) {
        float Qtau;
        if (tau == W) {
            Qtau = 1.f;  // Q(Τ+1) = 1
        } else {
            for (int j = 0; j < m; ++j) {
                los[j] = p.shrink ? boundsLo[j] : 0;
                his[j] = static_cast<int>(searchEnd);
            }
            float zlo = 0.f, zhi = 1.f;
            for (int it = 0; it < p.iterations; ++it) {
                float z = 0.5f * (zlo + zhi);
                float val = 0.f;  // in float, term by term, as the GLSL twin
                for (int j = 0; j < m; ++j) {
                    const auto& S = m_acc[static_cast<std::size_t>(idx[j])].knots;
                    InverseValue iv = inverseAccumulation(S, z, los[j], his[j]);
                    const float term = c[j] * iv.u;
                    val = val + term;
                    found[j] = iv.index;
                }
                if (val <= static_cast<float>(tau)) {
                    zlo = z;
                    if (p.shrink) for (int j = 0; j < m; ++j) los[j] = found[j];
                } else {
                    zhi = z;
                    if (p.shrink) for (int j = 0; j < m; ++j) his[j] = std::min(found[j], static_cast<int>(searchEnd));
                }
            }
            Qtau = 0.5f * (zlo + zhi);
            // Outside the support Q is 0 or 1 exactly (no 2^-10 leak into frames q does not reach).
            if (zlo == 0.f && qStart > static_cast<float>(tau)) Qtau = 0.f;
            else if (zhi == 1.f && qEnd <= static_cast<float>(tau)) Qtau = 1.f;
            if (p.shrink) for (int j = 0; j < m; ++j) boundsLo[j] = los[j];
        }
        q[static_cast<std::size_t>(tau - 1)] = static_cast<float>((Qtau - Qprev) * e);
        Qprev = Qtau;
    }
    return e;
}

ShutterFunction interpolateShutters(const ShutterFunction& a, const ShutterFunction& b, float u,
                                    const InterpolationParams& p) {
    if (u <= 0.f) return a;
    if (u >= 1.f) return b;
    ShutterFunction sh[2] = {a, b};
    ShutterSet set(sh);
    float c[2] = {1.f - u, u};
    ShutterFunction q;
    q.weights.resize(static_cast<std::size_t>(a.window()));
    set.interpolate(c, q.weights, p);
    for (float& w : q.weights) w = std::clamp(w, 0.f, 1.f);
    return q;
}

}  // namespace tl::temporal
