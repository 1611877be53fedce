#pragma once
// Linearizing the camera response (dissertation 2.3.1: "We convert our images by fitting a
// gamma correction followed by a normalization step").
//
// The text calibrates nothing else, so the fit is made against the response the input is tagged
// with (its colour space: sRGB, Rec.709, a gamma or linear): γ minimizes
//     Σ_k (log L(V_k) − γ log V_k)²   over V_k = 0.05, 0.06, …, 1.0 (encoded, 0…1),
// a least-squares line through the origin in log–log space (for a pure power tag it returns that
// power exactly; for sRGB about 2.3). The normalization then divides by the linearized white
// level W (the largest encoded value the camera can store, 1.0), so that
//     L = (V / W)^γ,   V encoded (integers normalized to 0…1), L linear with white = 1.
// Detection thresholds (saturation at 1.0, growth to 0.9) apply to V, before this step.
#include "core/color/transfer.h"
#include "core/document/fields.h"
#include "core/image/image.h"

namespace tl::lightpaint {

struct Linearization {
    float gamma = 2.2f;
    float white = 1.0f;  // encoded value that maps to linear 1

    float apply(float v) const;
    bool operator==(const Linearization&) const = default;
};

template <class V, FieldsOf<Linearization> Self>
void visitFields(V& v, Self& l) {
    v.field("gamma", l.gamma, Range{0.1f, 10.0f}, "Fitted camera gamma");
    v.field("white", l.white, Range{1e-6f, 1e6f}, "Encoded white level (normalization)");
}

/// The gamma fit of a tagged response (see the header comment).
Linearization fitLinearization(const ColorSpace& response);

/// Encoded frame (any sample type, 1–4 channels) → linear float with the first 3 channels
/// (grey is replicated to RGB; alpha is dropped).
Image linearizeFrame(ConstImageView encoded, const Linearization& lin);

/// Encoded → float RGB 0…1 without linearizing (for detection and tracking on camera values).
Image encodedRgb(ConstImageView encoded);

}  // namespace tl::lightpaint
