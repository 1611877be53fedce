#include "temporal/lut.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "core/parallel.h"

namespace tl::temporal {

int ShutterLut::defaultResolution(int shutters) {
    if (shutters <= 2) return 1024;
    if (shutters == 3) return 96;
    return 32;
}

int ShutterLut::index(const int* y) const {
    const int d = m_count - 1;
    std::size_t k = 0;
    for (int j = 0; j < d; ++j) k = k * static_cast<std::size_t>(m_res + 1) + static_cast<std::size_t>(y[j]);
    return m_offset[k];
}

ShutterLut::ShutterLut(const ShutterSet& set, int resolution, const InterpolationParams& p) {
    m_count = set.count();
    assert(m_count >= 1 && m_count <= kMaxShutters);
    m_window = set.window();
    m_res = resolution > 0 ? resolution : defaultResolution(m_count);
    const int d = m_count - 1;
    std::size_t dense = 1;
    for (int j = 0; j < d; ++j) dense *= static_cast<std::size_t>(m_res + 1);
    m_offset.assign(dense, -1);
    // Enumerate the ordered integer tuples 0 ≤ y_0 ≤ … ≤ y_{d−1} ≤ R.
    std::vector<std::vector<int>> tuples;
    std::vector<int> y(static_cast<std::size_t>(std::max(d, 1)), 0);
    for (std::size_t k = 0; k < dense; ++k) {
        std::size_t r = k;
        for (int j = d - 1; j >= 0; --j) {
            y[static_cast<std::size_t>(j)] = static_cast<int>(r % static_cast<std::size_t>(m_res + 1));
            r /= static_cast<std::size_t>(m_res + 1);
        }
        bool ordered = true;
        for (int j = 1; j < d; ++j) ordered &= y[static_cast<std::size_t>(j - 1)] <= y[static_cast<std::size_t>(j)];
        if (!ordered) continue;
        m_offset[k] = static_cast<std::int32_t>(tuples.size());
        tuples.push_back(std::vector<int>(y.begin(), y.begin() + d));
    }
    m_rows = tuples.size();
    m_q.assign(m_rows * static_cast<std::size_t>(m_window), 0.f);
    parallelFor(static_cast<int>(m_rows), [&](int b, int e) {
        std::vector<float> c(static_cast<std::size_t>(m_count));
        for (int r = b; r < e; ++r) {
            const auto& t = tuples[static_cast<std::size_t>(r)];
            int prev = 0;
            for (int j = 0; j < d; ++j) {
                c[static_cast<std::size_t>(j)] = static_cast<float>(t[static_cast<std::size_t>(j)] - prev) / static_cast<float>(m_res);
                prev = t[static_cast<std::size_t>(j)];
            }
            c[static_cast<std::size_t>(d)] = static_cast<float>(m_res - prev) / static_cast<float>(m_res);
            set.interpolate(c, std::span<float>(m_q.data() + static_cast<std::size_t>(r) * m_window, static_cast<std::size_t>(m_window)), p);
        }
    });
    m_e.assign(m_rows, 0.f);
    for (std::size_t r = 0; r < m_rows; ++r) {
        double e = 0;
        for (int t = 0; t < m_window; ++t) e += m_q[r * static_cast<std::size_t>(m_window) + static_cast<std::size_t>(t)];
        m_e[r] = static_cast<float>(e);
    }
    double emax = 0.0;
    for (int i = 0; i < m_count; ++i) emax = std::max(emax, set.accumulation(i).exposure);
    m_bound = set.spread() * d / m_res + std::ldexp(1.0, -p.iterations);
    m_weightBound = 2.0 * emax * m_bound;
}

int ShutterLut::cell(const float* c, const float** rows, float* weights, float* exposures) const {
    const int d = m_count - 1;
    if (d == 0) {
        rows[0] = m_q.data();
        weights[0] = 1.f;
        if (exposures) exposures[0] = m_e[0];
        return 1;
    }
    // Cumulative coordinates, clamped to the ordered region.
    float sum = 0.f;
    for (int i = 0; i < m_count; ++i) sum += std::max(c[i], 0.f);
    const float inv = sum > 0.f ? static_cast<float>(m_res) / sum : 0.f;
    int base[kMaxShutters];
    float frac[kMaxShutters];
    float acc = 0.f, prevY = 0.f;
    for (int j = 0; j < d; ++j) {
        acc += std::max(c[j], 0.f);
        float yj = std::clamp(acc * inv, prevY, static_cast<float>(m_res));
        prevY = yj;
        int b = std::min(static_cast<int>(yj), m_res - 1);
        base[j] = b;
        frac[j] = yj - static_cast<float>(b);
    }
    // Order of decreasing fraction (ties: the later coordinate first keeps the tuple ordered).
    int order[kMaxShutters];
    for (int j = 0; j < d; ++j) order[j] = j;
    auto before = [&](int a, int b) { return frac[a] > frac[b] || (frac[a] == frac[b] && a > b); };
    for (int i = 1; i < d; ++i)  // insertion sort of at most 3 entries
        for (int j = i; j > 0 && before(order[j], order[j - 1]); --j) std::swap(order[j], order[j - 1]);
    int v[kMaxShutters];
    for (int j = 0; j < d; ++j) v[j] = base[j];
    int n = 0;
    float prevF = 1.f;
    for (int s = 0; s <= d; ++s) {
        float f = s < d ? frac[order[s]] : 0.f;
        float w = prevF - f;
        if (w > 0.f) {
            const int r = index(v);
            rows[n] = m_q.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(m_window);
            weights[n] = w;
            if (exposures) exposures[n] = m_e[static_cast<std::size_t>(r)];
            ++n;
        }
        if (s < d) v[order[s]] += 1;
        prevF = f;
    }
    if (n == 0) {  // all fractions 1 cannot happen (frac < 1), but stay safe
        const int r = index(v);
        rows[0] = m_q.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(m_window);
        weights[0] = 1.f;
        if (exposures) exposures[0] = m_e[static_cast<std::size_t>(r)];
        n = 1;
    }
    return n;
}

void ShutterLut::lookup(const float* c, float* q) const {
    const float* rows[kMaxShutters];
    float w[kMaxShutters];
    int n = cell(c, rows, w);
    for (int t = 0; t < m_window; ++t) {
        float s = 0.f;
        for (int k = 0; k < n; ++k) s += w[k] * rows[k][t];
        q[t] = s;
    }
}

}  // namespace tl::temporal
