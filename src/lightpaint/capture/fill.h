#pragma once
// Light-source removal (dissertation 2.3.1, "Light-source replacement").
//
// Guide: the trimmed mean T of the frames (per pixel and channel, the 10 % darkest and the
// 10 % brightest samples removed, the rest averaged): the mean ghosts the bright source, the
// median is too dark. To keep peak memory independent of the capture's length, T is taken over
// `guideFrames` frames spread evenly over the capture, not over all of them.
//
// Fill: the light's mask (grown by growPx) is reconstructed by the guided modified-Poisson
// problem of Tanaka et al. (solvers/poisson.h) with the pixels around it as constraints and the
// scaled guide k·G as the guide (G = T − A, the guide in the lighting images' domain). The
// text's scale k: the patch lies right under the light, so it would appear fully lit; the
// largest plausible gradient there is the mean magnitude of the top 1 % gradients of the region
// over the images whose light does not cover it; k makes G's own top-1 % mean match it:
//     k = mean(top 1 % |∇L_j| over Ω, j not covering Ω) / mean(top 1 % |∇G| over Ω),
// clamped to [1/8, 8] (a flat guide, or no uncovered image, gives k = 1). Gradients are forward
// differences of the channel mean.
#include <span>
#include <vector>

#include "core/document/fields.h"
#include "core/geometry/raster.h"
#include "core/image/image.h"
#include "core/progress.h"
#include "solvers/poisson.h"

namespace tl::lightpaint {

struct FillParams {
    float trim = 0.1f;            // fraction removed at each end for the trimmed mean (text: 10 %)
    int guideFrames = 24;         // frames the trimmed mean and gradient statistic use
    int growPx = 2;               // the light mask is grown by this before the fill (px)
    float topFraction = 0.01f;    // the text's top 1 % gradients
    bool removeSpecular = false;  // 2.3.1 "Specularities": threshold again, fill the same way
    float specularThreshold = 0.95f;  // encoded, all channels, the light itself excluded
    solvers::PoissonParams poisson{};

    bool operator==(const FillParams& o) const {
        return trim == o.trim && guideFrames == o.guideFrames && growPx == o.growPx && topFraction == o.topFraction &&
               removeSpecular == o.removeSpecular && specularThreshold == o.specularThreshold &&
               poisson.epsilon == o.poisson.epsilon;
    }
};

template <class V, FieldsOf<FillParams> Self>
void visitFields(V& v, Self& p) {
    v.field("trim", p.trim, Range{0.0f, 0.49f}, "Fraction trimmed at each end of the trimmed mean");
    v.field("guide_frames", p.guideFrames, Range{3, 1000}, "Frames in the trimmed mean");
    v.field("grow_px", p.growPx, Range{0, 64}, "Growth of the light mask before the fill (px)");
    v.field("top_fraction", p.topFraction, Range{0.0001f, 1.0f}, "Fraction of the strongest gradients (1 %)");
    v.field("remove_specular", p.removeSpecular, "Remove saturated highlights besides the light");
    v.field("specular_threshold", p.specularThreshold, Range{0.0f, 1.0f}, "Highlight threshold (encoded)");
    v.field("poisson", p.poisson, "The modified-Poisson solve");
}

/// Per pixel and channel: sort the K samples, drop floor(trim·K) at each end, average the rest.
/// frames: same spec, any type, 1–4 channels. Returns Float of that channel count. With a
/// 256-entry `lut`, U8 samples are mapped through it first (8-bit frames linearized on the fly).
Image trimmedMean(std::span<const ConstImageView> frames, float trim, std::span<const float> lut = {});

/// Mean of the largest `fraction` of the gradient magnitudes (forward differences of the channel
/// mean) of `img` inside `box`; 0 for an empty box.
float topGradientMean(ConstImageView img, const PixelRect& box, float fraction);

/// The same statistic pooled over several images (all gradients of all images, then the top).
float topGradientMeanPooled(std::span<const ConstImageView> imgs, const PixelRect& box, float fraction);

/// Fill `mask` (> 0.5) in `image` (Float RGB, in place) from `guide` (same spec) scaled by
/// `guideScale`, solving only around the mask. Errors: cancellation.
Status fillRegion(ImageView image, ConstImageView mask, ConstImageView guide, float guideScale,
                  const solvers::PoissonParams& params, Progress& progress);

/// The bounding box of mask > 0.5, grown by `margin` and clipped; empty for an empty mask.
PixelRect maskBounds(ConstImageView mask, int margin = 0);

/// mask grown by `radius` px (a disc), 1-channel Float.
Image growMask(ConstImageView mask, int radius);

}  // namespace tl::lightpaint
