#pragma once
// The per-pixel temporal sum F_p(t) = Σ_τ q_p(τ) V(t+τ)_p (dissertation 4.3.1) with q_p the
// displacement interpolation (interpolation.h) of N shutters at the pixel's coefficients, in
// linear light; divided by e(q_p) when normalize (a static scene keeps its brightness).
//
// CPU, multithreaded by rows (bit-identical for any thread count), memory-bound by design: a row
// is cut into tiles of 64 pixels; each tile's q are computed first (LUT, exact or naive), then each
// input frame's tile is read once and accumulated in float registers, frames whose weights are all
// zero on the tile are not read at all, and the tile is written once. With aggregation the
// coefficients are given at half resolution and one q serves each 2×2 block (Tables 4.1/4.2).
// With more than four shutters, each pixel is evaluated exactly on its four largest coefficients
// (renormalized). twin: shaders/temporal/temporal_sum.comp (temporal/gpu_temporal_sum.h).
#include <cstdint>
#include <span>
#include <vector>

#include "core/error.h"
#include "core/image/image.h"
#include "temporal/interpolation.h"
#include "temporal/lut.h"

namespace tl::temporal {

/// N coefficients per pixel, interleaved, row-major: values[(y·width + x)·count + i].
struct CoefficientMap {
    int width = 0, height = 0, count = 0;
    std::vector<float> values;
    const float* at(int x, int y) const {
        return values.data() + (static_cast<std::size_t>(y) * width + x) * static_cast<std::size_t>(count);
    }
    float* at(int x, int y) { return values.data() + (static_cast<std::size_t>(y) * width + x) * static_cast<std::size_t>(count); }
    /// One shutter with coefficient 1 everywhere (or shutter `which` of `count`).
    static CoefficientMap uniform(int width, int height, int count, int which = 0);
};

enum class InterpolationMethod { Lut, Exact, Naive };

struct TemporalSumParams {
    InterpolationMethod method = InterpolationMethod::Lut;  // Lut falls back to Exact for N > 4
    InterpolationParams interpolation;                      // iterations (shrink is set by method)
    bool normalize = true;
};

/// The per-pixel shutter q at coefficients c, by the method (the LUT when given and N ≤ 4, else
/// exact on the four largest coefficients). Returns e(q).
double pixelShutter(const ShutterSet& set, const ShutterLut* lut, const float* c, float* q,
                    const TemporalSumParams& p);

/// frames: set.window() views of one size and channel count (Half fastest; any type); out: the
/// same size and channels, Half or Float. coefficients: the frames' size, or half of it rounded
/// up (2×2 aggregation); count == set.count(). lut: the set's LUT for the Lut method (built here
/// when null). Errors on shape mismatch.
Status temporalSum(const ShutterSet& set, const CoefficientMap& coefficients, std::span<const ConstImageView> frames,
                   ImageView out, const TemporalSumParams& p, const ShutterLut* lut = nullptr);

/// Every pixel's weights q/e(q) for one coefficient map and shutter set, laid out by tile (the
/// order the sum reads them). With static annotations and shutters (playback), computing them once
/// leaves each frame only the sum itself: W floats per pixel more to read, no interpolation.
struct PixelWeights {
    int width = 0, height = 0, window = 0;
    bool aggregate = false;
    std::vector<float> qt;           // per tile: window × 64 weights
    std::vector<std::uint8_t> any;   // per tile: window flags, 0 where every weight is 0
    std::size_t bytes() const { return qt.size() * sizeof(float) + any.size(); }
};
Expected<PixelWeights> precomputeWeights(const ShutterSet& set, const CoefficientMap& coefficients, int width, int height,
                                         const TemporalSumParams& p, const ShutterLut* lut = nullptr);
/// The sum with precomputed weights; the same result, bit for bit, as temporalSum with the
/// coefficients and parameters the weights were made from.
Status temporalSum(const PixelWeights& weights, std::span<const ConstImageView> frames, ImageView out);

/// A box shutter's running sum over time (its cost does not grow with the window): the sum of
/// frames [t, t + width) kept exactly in double — every finite half is a multiple of 2⁻²⁴ below
/// 2¹⁶, so any sum of up to 8192 of them and every difference of such sums is exact in 53 bits —
/// so moving the window by k frames costs 2k frame reads and the result is bit-identical to the
/// direct sum, whatever path led to it. Frames must be Half; Inf and NaN propagate.
class BoxRunningSum {
public:
    explicit BoxRunningSum(int width) : m_width(width) {}
    int width() const { return m_width; }
    /// First frame of the window now summed (−1 before the first reset).
    int start() const { return m_start; }
    /// Sum frames[0…width) from scratch, as window start `t`.
    Status reset(int t, std::span<const ConstImageView> frames);
    /// Move the window from start() to start() + k: add `entering` (k frames at the end), remove
    /// `leaving` (k frames at the start).
    Status advance(std::span<const ConstImageView> leaving, std::span<const ConstImageView> entering);
    /// out = scale · sum (scale = 1 / width normalizes a box of ones); Half or Float, the frames'
    /// size and channels.
    Status write(ImageView out, double scale) const;

private:
    int m_width, m_start = -1;
    ImageSpec m_spec;
    std::vector<double> m_acc;
};

/// True when the shutter is a box: one run of equal non-zero weights, zeros elsewhere.
bool isBoxShutter(const ShutterFunction& s, int* first = nullptr, int* length = nullptr);

}  // namespace tl::temporal
