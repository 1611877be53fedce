#pragma once
// Dense optical flow between two frames with OpenCV's DIS (Dense Inverse Search, Kroeger et
// al. 2016), forward and backward, and an occlusion mask from the forward–backward check.
//
// Conventions. A flow field is a 2-channel float Image (u, v) in pixels, pixel centres at
// integer coordinates (OpenCV's): the forward flow F of a pair (A, B) says where A's pixel p
// went, A(p) ≈ B(p + F(p)); the backward flow G says where B's pixel q came from,
// B(q) ≈ A(q + G(q)).
//
// DIS works on 8-bit grey. Frames are linear light; the grey image is the Rec.709 luma of the
// linear RGB, Y = 0.2126 R + 0.7152 G + 0.0722 B (a 1-channel frame is Y itself; alpha is
// ignored), encoded with the sRGB curve before it is quantized to 0…255 (values above 1 clamp).
// Quantizing linear values directly would leave the shadows a handful of codes, where DIS's
// patch matching sees only noise.
//
// Forward–backward consistency (Sundaram, Brox and Keutzer 2010): with q = p + F(p) and G(q)
// sampled bilinearly, the error e(p) = |F(p) + G(q)| (px) is near zero where both flows see the
// same surface. p is occluded — visible in A, hidden or outside the frame in B — when
//     |F + G(q)|² > relTolerance · (|F|² + |G(q)|²) + absTolerancePx²
// or q falls outside B. The mask is what retime and frame interpolation trust the flow by.
//
// Why: the shutter mode's full exposure (chapter 4.3, appendix B.1) makes in-between frames of
// a normal clip from flow, and retime moves annotations with the flow (chapter 5.3.3); both
// need to know where the flow cannot be trusted.
#include <string>

#include "core/document/fields.h"
#include "core/error.h"
#include "core/image/image.h"
#include "core/progress.h"

namespace tl::vision {

enum class DisPreset { UltraFast, Fast, Medium };

/// DIS settings. The preset fills every parameter left at −1 with OpenCV's value for it
/// (ultrafast / fast / medium: finest scale 2/2/1, patch stride 4/4/3, descent iterations
/// 12/16/25, variational refinement iterations 0/5/5; patch size 8 and refinement α 20, γ 10,
/// δ 5 for all three); a value ≥ 0 overrides it.
struct DisFlowParams {
    DisPreset preset = DisPreset::Medium;
    int finestScale = -1;            // pyramid level the flow is computed at (0 = full size)
    int patchSize = -1;              // px
    int patchStride = -1;            // px
    int gradientDescentIterations = -1;
    int variationalRefinementIterations = -1;
    float variationalRefinementAlpha = -1.0f;  // smoothness weight
    float variationalRefinementGamma = -1.0f;  // gradient constancy weight
    float variationalRefinementDelta = -1.0f;  // colour constancy weight
    bool useMeanNormalization = true;          // patch means subtracted: robust to exposure changes
    bool useSpatialPropagation = true;
    // Motion-boundary refinement (see refineMotionBoundaries); 0 turns it off.
    int boundaryRadiusPx = 8;
    // The forward–backward check (see the header comment).
    float occlusionRelTolerance = 0.01f;
    float occlusionAbsTolerancePx = 0.5f;
    bool operator==(const DisFlowParams&) const = default;
};

template <class V, FieldsOf<DisFlowParams> Self>
void visitFields(V& v, Self& p) {
    v.choice("preset", p.preset,
             {{"ultrafast", DisPreset::UltraFast}, {"fast", DisPreset::Fast}, {"medium", DisPreset::Medium}},
             "Speed / quality trade-off the other settings default to");
    v.field("finest_scale", p.finestScale, Range{-1, 6}, "Pyramid level of the result (-1: the preset's)");
    v.field("patch_size", p.patchSize, Range{-1, 64}, "Patch size in px (-1: the preset's)");
    v.field("patch_stride", p.patchStride, Range{-1, 64}, "Patch stride in px (-1: the preset's)");
    v.field("gradient_descent_iterations", p.gradientDescentIterations, Range{-1, 1000},
            "Patch descent iterations (-1: the preset's)");
    v.field("variational_refinement_iterations", p.variationalRefinementIterations, Range{-1, 1000},
            "Variational refinement iterations per level (-1: the preset's)");
    v.field("variational_refinement_alpha", p.variationalRefinementAlpha, Range{-1.f, 1000.f},
            "Smoothness weight (-1: the preset's)");
    v.field("variational_refinement_gamma", p.variationalRefinementGamma, Range{-1.f, 1000.f},
            "Gradient constancy weight (-1: the preset's)");
    v.field("variational_refinement_delta", p.variationalRefinementDelta, Range{-1.f, 1000.f},
            "Colour constancy weight (-1: the preset's)");
    v.field("use_mean_normalization", p.useMeanNormalization, "Normalize patch means");
    v.field("use_spatial_propagation", p.useSpatialPropagation, "Propagate good patches to neighbours");
    v.field("boundary_radius_px", p.boundaryRadiusPx, Range{0, 64},
            "How far (px) motion-boundary refinement looks for a better motion (0: off)");
    v.field("occlusion_rel_tolerance", p.occlusionRelTolerance, Range{0.f, 1.f},
            "Forward-backward check: tolerance relative to the motion's squared length");
    v.field("occlusion_abs_tolerance_px", p.occlusionAbsTolerancePx, Range{0.f, 100.f},
            "Forward-backward check: absolute tolerance (px)");
}

/// A canonical text of the parameters (their JSON), for cache keys: equal parameters give
/// equal keys.
std::string flowParamsKey(const DisFlowParams& p);

/// The 8-bit grey frame DIS sees (see the header comment): exact, Y is rounded to the nearest
/// code of its sRGB encoding. Accepts float or half, 1, 3 or 4 channels (linear light).
Expected<Image> flowGrey(ConstImageView linear);

/// Forward flow from `from` to `to` (both linear float/half of one size, or both 8-bit grey as
/// flowGrey makes them): from(p) ≈ to(p + F(p)). A 2-channel float Image: DIS, then
/// refineMotionBoundaries when boundaryRadiusPx > 0 (the occlusion fill needs both directions:
/// computeFlowPair).
Expected<Image> computeFlow(ConstImageView from, ConstImageView to, const DisFlowParams& p = {});

/// DIS smooths the flow across motion boundaries (its patches are 8 px at finest scale 1, i.e.
/// 16 px of the frame, and the variational step smooths further): a foreground's motion bleeds
/// several pixels into the background and back. Where the flow varies by more than 1 px within
/// a pixel's 3×3 neighbourhood, the pixel's flow is replaced by the best of 17 candidates (its
/// own and those of the pixels radius/2 and radius px away in 8 directions), the one with the
/// least sum of absolute grey differences Σ |A(p + w) − B(p + w + v)| over a 5×5 window w
/// (B sampled bilinearly). Candidates of the right surface match; those of the other do not.
/// `from`/`to` are the 8-bit grey frames; `flow` is refined from `from` to `to`.
Image refineMotionBoundaries(ConstImageView fromGrey, ConstImageView toGrey, ConstImageView flow, int radiusPx);

/// The flow of occluded pixels (no match in the other frame: nothing verifies it) is replaced
/// by the motion of the surface they belong to, the one being covered (or, for the backward
/// flow, revealed). Along each of 4 axes the nearest unoccluded pixels on either side
/// (≤ maxDistancePx away) give motions v_a, v_b. When one of them matches p's 5×5 window
/// (mean |A − B| under 4 grey codes, the window cost of refineMotionBoundaries) p was flagged
/// by a smeared flow, not hidden, and takes the better match. Otherwise the occluder is the side
/// the other frame shows at p's own position — the one with the smaller |other(p) + v| — and p
/// takes the other side's motion. The axis with the largest |v_a − v_b| decides; a pixel with no unoccluded
/// pair, or whose sides move alike (within 1 px), keeps its flow. `occluded` is the flow's own
/// direction's mask, `other` the opposite direction's flow.
Image fillOccludedFlow(ConstImageView fromGrey, ConstImageView toGrey, ConstImageView flow, ConstImageView occluded,
                       ConstImageView other, int maxDistancePx);

/// e(p) = |F(p) + G(p + F(p))| in px, G sampled bilinearly (clamped to the frame); +∞ where
/// p + F(p) is outside the frame. A 1-channel float Image.
Image consistencyError(ConstImageView forward, ConstImageView backward);

/// 255 where the forward–backward check fails (p occluded or leaving the frame), else 0.
/// A 1-channel U8 Image.
Image occlusionMask(ConstImageView forward, ConstImageView backward, const DisFlowParams& p = {});

/// Both flows of a pair and what each direction's check says. The checks are of the flows
/// before the occlusion fill (a filled flow is a guess the check cannot verify): a pixel the
/// mask marks keeps its mark, with the motion of the surface it belongs to.
struct FlowPair {
    Image forward;            // A → B, 2-channel float
    Image backward;           // B → A, 2-channel float
    Image forwardError;       // consistencyError(forward, backward), on A's pixels
    Image backwardError;      // consistencyError(backward, forward), on B's pixels
    Image forwardOcclusion;   // occlusionMask(forward, backward): A's pixels hidden in B
    Image backwardOcclusion;  // occlusionMask(backward, forward): B's pixels hidden in A
    std::size_t byteSize() const;
};

/// Forward and backward flow of (a, b) and their checks: DIS both ways, refineMotionBoundaries
/// on each, the forward–backward checks, then fillOccludedFlow on each (the last two steps
/// only when boundaryRadiusPx > 0, the fill looking up to 4 × boundaryRadiusPx away). Steps progress through "optical flow"
/// (0…2); returns Error::cancelled() when it asks to stop.
Expected<FlowPair> computeFlowPair(ConstImageView a, ConstImageView b, const DisFlowParams& p, Progress& progress);

/// Backward warp: out(p) = image(p + flow(p)), bilinear, borders clamped. With the backward
/// flow of (A, B), warp(A, G) is A moved onto B. Float images of 1–4 channels; float result.
Image warp(ConstImageView image, ConstImageView flow);

}  // namespace tl::vision
