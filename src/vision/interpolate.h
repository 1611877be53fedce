#pragma once
// In-between frames from bidirectional optical flow, with occlusion-aware blending: what the
// shutter mode's full exposure (chapter 4.3 and appendix B.1: a normal clip is made fully
// exposed with virtual intermediate frames) and retime's slow motion use.
//
// The method is the interpolation of Baker et al. (2011, "A database and evaluation
// methodology for optical flow", section 3.2), made symmetric:
//  1. Flow at time t. Every pixel p of A moves to x = p + t F(p); every pixel q of B comes from
//     x = q + (1 − t) G(q), carrying the A → B motion −G(q). Each one is splatted to the pixels
//     of the 2×2 cell around x it overlaps; where several land on one pixel, the one that
//     matches best wins: score = mean |A − B| along its own flow (linear values) plus
//     occlusionPenalty where the forward–backward check failed for it. So a foreground that
//     covers the background keeps its own motion, and a pixel that disappears from B loses to
//     one that is seen in both frames.
//  2. Pixels no one reached (the scene stretches, or disocclusions) are filled by pull–push
//     (the average of the nearest valid motions, coarse to fine).
//  3. With u = u_t(x), x0 = x − t u in A and x1 = x + (1 − t) u in B (bicubic samples):
//        I_t(x) = (wA A(x0) + wB B(x1)) / (wA + wB),
//        wA = (1 − t) exp(−|F(x0) − u|² / 2σ²),   wB = t exp(−|G(x1) + u|² / 2σ²),
//     zero for a sample outside its frame. A point hidden in B (its B sample shows the
//     occluder, whose motion differs from u) is taken from A alone, and the other way round.
//     Where neither frame agrees with u (both weights below 1e-3 of their time weights), the
//     plain cross-fade (1 − t) A(x0) + t B(x1) is used.
//
// Units: flows in px (flow.h conventions), t in [0, 1] (0 is A, 1 is B). Images: float of 1–4
// channels, linear light; alpha is blended like colour, so it should be premultiplied.
#include <vector>

#include "core/document/fields.h"
#include "core/error.h"
#include "core/image/image.h"
#include "core/progress.h"
#include "vision/flow.h"

namespace tl::vision {

struct InterpolateParams {
    float consistencySigmaPx = 1.0f;  // σ of step 3
    float occlusionPenalty = 1.0f;    // added to a splat's score where its direction's check failed
    bool occlusionAware = true;       // false: the plain cross-fade everywhere (the reference it improves on)
    bool cubic = true;                // bicubic samples (false: bilinear, a little softer and faster)
    bool operator==(const InterpolateParams&) const = default;
};

template <class V, FieldsOf<InterpolateParams> Self>
void visitFields(V& v, Self& p) {
    v.field("consistency_sigma_px", p.consistencySigmaPx, Range{0.05f, 100.f},
            "How far (px) a frame's own flow may differ from the in-between motion and still be blended");
    v.field("occlusion_penalty", p.occlusionPenalty, Range{0.f, 100.f},
            "Splat priority lost by a pixel that failed the forward-backward check");
    v.field("occlusion_aware", p.occlusionAware, "Take occluded points from the frame that sees them");
    v.field("cubic", p.cubic, "Bicubic resampling (else bilinear)");
}

/// The A → B motion passing through each pixel at time t (steps 1–2): a 2-channel float Image.
Expected<Image> intermediateFlow(ConstImageView a, ConstImageView b, const FlowPair& flow, float t,
                                 const InterpolateParams& p = {});

/// The frame at time t between a (t = 0) and b (t = 1); `flow` is computeFlowPair(a, b).
Expected<Image> interpolateFrame(ConstImageView a, ConstImageView b, const FlowPair& flow, float t,
                                 const InterpolateParams& p = {});

/// k in-between frames at t = i / (k + 1), i = 1…k. Steps progress through "interpolation"
/// (0…k); returns Error::cancelled() when it asks to stop.
Expected<std::vector<Image>> interpolateFrames(ConstImageView a, ConstImageView b, const FlowPair& flow, int k,
                                               const InterpolateParams& p, Progress& progress);

}  // namespace tl::vision
