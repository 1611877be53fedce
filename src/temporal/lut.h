#pragma once
// timelight's acceleration beyond the text: q depends only on the coefficient vector c, so for
// N ≤ 4 shutters whose weights are fixed within a frame, q is tabulated on the quantized
// coefficient simplex and looked up per pixel by piecewise-linear (Freudenthal) interpolation.
//
// Grid: with y_j = R·(c_0 + … + c_j), j = 0…N−2 (0 ≤ y_0 ≤ … ≤ y_{N−2} ≤ R), the vertices are the
// integer points of that ordered region, i.e. the coefficient vectors with entries in 1/R steps.
// A point's cell is the Freudenthal simplex of its y: base floor(y), then unit steps in the order
// of decreasing fractional part; its weights are the differences of the sorted fractions. The
// vertices of the cell around c differ from c by less than 1/R in each y_j, so by at most
// ‖δ‖₁ ≤ 2(N−1)/R in c. Each vertex holds q computed by ShutterSet::interpolate (exact at the N
// corners: there q is the shutter itself).
//
// Error bound (stated and tested): the looked-up q is a convex mix of the vertices' q, whose
// cumulative sums Q differ from the exact Q at c by at most D·‖δ‖₁/2 (interpolation.h) plus the
// two bisections' 2^−(iterations+1) each, so for every u = 0…Τ+1
//     |Q_lut(u) − Q_exact(u)| ≤ B = D·(N−1)/R + 2^−iterations,
// with D the shutters' spread (≤ Τ+1), and each weight |q_lut(τ) − q(τ)| ≤ 2·e_max·B. e(q) is
// linear in c and therefore exact. (Closed shutters renormalize the others nonlinearly; the bound
// is stated for open shutters.) The bound is a worst case over shutters that move exposure by
// whole windows; measured errors are far smaller (docs/shutter.md).
#include <cstdint>
#include <span>
#include <vector>

#include "temporal/interpolation.h"

namespace tl::temporal {

class ShutterLut {
public:
    static constexpr int kMaxShutters = 4;
    /// Default resolution R for N shutters: 1024 (N ≤ 2), 96 (3), 32 (4).
    static int defaultResolution(int shutters);

    ShutterLut() = default;
    /// Tabulate q for every vertex (parallel). set.count() must be 1…4; resolution 0 → default.
    ShutterLut(const ShutterSet& set, int resolution = 0, const InterpolationParams& p = {});

    bool empty() const { return m_count == 0; }
    int shutters() const { return m_count; }
    int window() const { return m_window; }
    int resolution() const { return m_res; }
    std::size_t vertices() const { return m_rows; }
    /// B of the header comment (bound on |Q_lut − Q_exact|).
    double cumulativeBound() const { return m_bound; }
    /// 2·e_max·B: the bound on each weight.
    double weightBound() const { return m_weightBound; }

    /// The cell around c: up to N vertex rows and their weights (sum 1), and when `exposures` is
    /// given each row's e(q). Returns the vertex count.
    int cell(const float* c, const float** rows, float* weights, float* exposures = nullptr) const;
    /// q at c (window() values).
    void lookup(const float* c, float* q) const;
    /// e(q) of a row cell() returned (Σ of its weights).
    float rowExposure(const float* row) const {
        return m_e[static_cast<std::size_t>(row - m_q.data()) / static_cast<std::size_t>(m_window)];
    }

private:
    int index(const int* y) const;
    int m_count = 0, m_window = 0, m_res = 0;
    std::size_t m_rows = 0;
    std::vector<std::int32_t> m_offset;  // dense (R+1)^(N−1) → row number, −1 outside the region
    std::vector<float> m_q;              // rows × window
    std::vector<float> m_e;              // each row's exposure
    double m_bound = 0.0, m_weightBound = 0.0;
};

}  // namespace tl::temporal
