#pragma once
// Displacement interpolation of shutter functions (dissertation 4.3.2, 4.3.4 and appendix B.2).
//
// Given N shutters s_i (one window of Τ+1 weights) and per-pixel coefficients c_i ≥ 0, Σc_i = 1,
// the interpolated shutter q moves exposure in time instead of blending values: two deltas at
// τ = 0 and τ = 15 at 50/50 give a delta at 7.5, never a mix of frames 0 and 15.
//
// Conventions (timelight's, stated in the issue): each input frame is one unit interval of time,
// so the normalized accumulation is piecewise linear on [0, Τ+1] with knots
//     S_i(0) = 0,   S_i(τ) = Σ_{k<τ} s_i(k) / e(s_i)  for τ = 1…Τ+1   (S_i(Τ+1) = 1),
// and a delta at τ = 0 reproduces the input. With e(q) = Σ c_i e(s_i) (closed shutters, e = 0,
// count here only) and the open shutters' coefficients renormalized to c'_i,
//     Q⁻¹(z) = Σ c'_i S_i⁻¹(z),   Q(u) = the z with Q⁻¹(z) = u,   q(τ) = (Q(τ+1) − Q(τ))·e(q).
// S_i⁻¹ is a binary search over the knots plus linear interpolation (the appendix's upper_bound);
// Q(u) is a bisection over z ∈ [0, 1] with a fixed number of iterations (9 by default: the result
// is the midpoint of the last interval, |error| ≤ 2⁻¹⁰; more for HDR; outside q's support,
// u < Q⁻¹(0) or u ≥ Q⁻¹(1), Q is exactly 0 or 1, so no frame outside it leaks in). Q(0) = 0 and Q(Τ+1) = 1
// exactly (Q⁻¹(0) ≥ 0, Q⁻¹(1) = Τ+1), so Σ q = e(q) exactly, and q ≥ 0 because the fixed-grid
// bisection is monotone in u. Where a single open shutter has all the weight (the inside of an
// annotation, or N = 1), q is that shutter exactly, closed shutters scaling it by e(q)/e(s_i).
//
// Search-space shrinking (appendix B.2): each bisection step carries the binary searches' indices
// as the next step's lower (z went up) or upper (z went down) bounds, and the bounds found for
// Q(τ) are the lower bounds of Q(τ+1). The naive variant searches the whole array every time;
// both return the same values (the searches find the same indices), only their cost differs.
//
// Error bound used by the LUT (lut.h): S_i has slope s_i(k)/e(s_i) ≤ 1, so every S_i⁻¹ and Q⁻¹
// has slope ≥ 1 in z. Changing c by δ (Σδ = 0) moves Q⁻¹ by at most D·‖δ‖₁/2 with
// D = max_z (max_i S_i⁻¹(z) − min_i S_i⁻¹(z)) ≤ Τ+1 (the shutters' spread, spreadOf()), hence Q
// by at most the same amount.
#include <cstdint>
#include <span>
#include <vector>

#include "temporal/shutter_function.h"

namespace tl::temporal {

/// The knots S(0…Τ+1) of a shutter's normalized accumulation.
struct Accumulation {
    std::vector<float> knots;  // Τ+2 values, 0 … 1 (all 0 for a closed shutter)
    double exposure = 0.0;     // e(s)
    bool closed() const { return exposure <= 0.0; }
};
Accumulation accumulate(const ShutterFunction& s);

/// S⁻¹(z) for z ∈ [0, 1] by binary search restricted to knot indices [lo, hi] (the first index
/// with S > z, as std::upper_bound) and linear interpolation. Returns the time u ∈ [0, Τ+1] and
/// the index found (1…Τ+1; 0 when the search converged to 0; Τ+2 when z ≥ 1, clamped to u = Τ+1).
struct InverseValue {
    float u = 0.f;
    int index = 0;
};
InverseValue inverseAccumulation(std::span<const float> knots, float z, int lo, int hi);

struct InterpolationParams {
    int iterations = 9;   // bisection steps: |Q error| ≤ 2^−(iterations+1)
    bool shrink = true;   // the appendix's search-space shrinking (false: the naive variant)
    bool operator==(const InterpolationParams&) const = default;
};

/// N shutters of one window, prepared for interpolation.
class ShutterSet {
public:
    ShutterSet() = default;
    /// All shutters must have the same window ≥ 1 (checked by the caller; asserted).
    explicit ShutterSet(std::span<const ShutterFunction> shutters);

    int count() const { return static_cast<int>(m_shutters.size()); }
    int window() const { return m_window; }
    const ShutterFunction& shutter(int i) const { return m_shutters[static_cast<std::size_t>(i)]; }
    const Accumulation& accumulation(int i) const { return m_acc[static_cast<std::size_t>(i)]; }
    /// D of the header comment: the largest spread of the shutters' quantile functions (frames).
    double spread() const { return m_spread; }

    /// Q⁻¹(z) = Σ c_i S_i⁻¹(z) over the given (renormalized, open) coefficients.
    double inverseQ(std::span<const float> c, float z) const;
    /// Q(u) by bisection (no bounds carried): for tests.
    float evaluateQ(std::span<const float> c, float u, int iterations = 9) const;

    /// q for coefficients c (count() values, ≥ 0, summing to 1; renormalized here if not) into
    /// q (window() values). Returns e(q).
    double interpolate(std::span<const float> c, std::span<float> q, const InterpolationParams& p = {}) const;

    /// Binary-search steps the last interpolate() call on this thread made (for the benchmark's
    /// naive-vs-shrinking comparison).
    static std::uint64_t& searchSteps();

private:
    std::vector<ShutterFunction> m_shutters;
    std::vector<Accumulation> m_acc;
    std::vector<double> m_start, m_end;  // S_i⁻¹(0), S_i⁻¹(1): each shutter's support
    int m_window = 0;
    double m_spread = 0.0;
};

/// Interpolate two shutters by displacement with weight u of b (keyframed shutter weights):
/// q = interpolation of {a, b} at c = (1 − u, u). Exact at u = 0 and u = 1.
ShutterFunction interpolateShutters(const ShutterFunction& a, const ShutterFunction& b, float u,
                                    const InterpolationParams& p = {});

}  // namespace tl::temporal
