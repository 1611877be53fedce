#pragma once
// A shutter function (dissertation ch. 4): s(τ) ∈ [0,1] for τ = 0…Τ, the weight of input frame
// t+τ in output frame t. A camera's shutter is a box; a delta at τ = 0 reproduces the input; any
// other curve (ramps, stutters, echoes) is a shutter the camera could not have had. Each input
// frame stands for one unit interval of time, so the window covers Τ+1 units.
//
// shutterSum is the temporal weighted sum under every shutter render: out = Σ_τ s(τ)·frames[τ]
// in linear light (divided by the exposure e(s) = Σ s(τ) when normalize, so a static scene keeps
// its brightness whatever the shutter's exposure — the document's choice).
#include <span>
#include <vector>

#include "core/document/fields.h"
#include "core/error.h"
#include "core/image/image.h"

namespace tl::temporal {

/// A shutter function s(τ) ∈ [0,1] for τ = 0…Τ: the weight of input frame t+τ in output frame t.
struct ShutterFunction {
    std::vector<float> weights;  // Τ+1 values
    int window() const { return static_cast<int>(weights.size()); }  // Τ+1
    double exposure() const;     // e(s) = Σ s(τ)
    bool operator==(const ShutterFunction&) const = default;
};

template <class V, FieldsOf<ShutterFunction> Self>
void visitFields(V& v, Self& s) {
    v.field("weights", s.weights, Range{0.f, 1.f}, "Weight s(tau) of input frame t+tau, tau = 0..T");
}

/// A box of `frames` ones starting at τ = 0, padded with zeros to `window` (0 → frames).
ShutterFunction boxShutter(int frames, int window = 0);
/// A delta at τ = `at` in a window of `window` frames (0 → at + 1).
ShutterFunction deltaShutter(int at, int window = 0);

/// out = Σ_τ s(τ)·frames[τ] (linear light), divided by e(s) when normalize (a closed shutter,
/// e(s) = 0, gives black); frames.size() == s.window(), all of one size and channel count, any
/// pixel type; out of the same size and channels, Half or Float. Multithreaded, reads each frame
/// with a non-zero weight once, bit-identical for any thread count. Errors on shape mismatch.
Status shutterSum(const ShutterFunction& s, std::span<const ConstImageView> frames, ImageView out, bool normalize);

}  // namespace tl::temporal
