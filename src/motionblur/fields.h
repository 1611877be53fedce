#pragma once
// Multi-directional motion blur (dissertation 3.3.3): a per-pixel motion field from a few drawn
// segments, and the blur that walks along it.
//
// Field. Each annotation segment from → to gives a motion m = to − from = (l cos θ, l sin θ)
// (pixels over the exposure). It constrains the pixels under the segment (a stroke `widthPx`
// wide) or, when it has a brush, the brushed area; a pixel is constrained where the stroke
// covers it by half or more, a later annotation overriding an earlier one. The two components
// are diffused over the image with the solvers' multigrid (ΔM = 0 off the constraints,
// solvers/diffusion.h), and length l = |M| and direction d = M / l are read after diffusion.
//
// Blur. For pixel p with n = ⌊l(p)⌋ the result is the mean of the n + 1 samples p_0 … p_n
// (bilinear, edge-clamped); l < 1 leaves the pixel unchanged. The text steps along the direction
// fixed at p: p_{i+1} = p_i + d(p) (Integration::Straight). Integration::Streamline re-reads the
// direction at every sample, p_{i+1} = p_i + d(p_i), so the samples follow the field's
// streamline — a spin blurs along circles instead of along their tangents. Streamline is the
// default (docs/motionblur.md). The walk is anchored as uniform motion is (kernels.h): the
// samples gather from where the content came from, p − t·m for t in [0, 1] (start anchor),
// [−½, ½] (middle, the default) or [−1, 0] (end — the text's formula p_{i+1} = p_i + d).
//
// Images are Float, 1–4 channels (the compositor passes premultiplied colour plus mask).
#include <span>
#include <vector>

#include <glm/vec2.hpp>

#include "core/error.h"
#include "core/geometry/polyline.h"
#include "core/geometry/raster.h"
#include "core/image/image.h"
#include "core/progress.h"
#include "motionblur/kernels.h"
#include "solvers/diffusion.h"

namespace tl::motionblur {

struct FieldAnnotation {
    glm::vec2 from{0.0f}, to{0.0f};
    float widthPx = 3.0f;
    std::vector<glm::vec2> brush;   // empty: the pixels under the segment
    float brushWidthPx = 24.0f;
};

/// The diffused motion field: Float, 2 channels (mx, my) in px, width × height. No annotation →
/// a zero field. Errors: cancellation.
Expected<Image> diffuseMotionField(int width, int height, std::span<const FieldAnnotation> annotations,
                                   const solvers::DiffusionParams& params, Progress& progress);

struct FieldBlurParams {
    bool streamline = true;
    Anchor anchor = Anchor::Middle;
};

/// dst = the field blur of src inside `region` (clipped; empty = whole image). src, dst: Float,
/// same size and channels, distinct; field: Float 2 channels, same size.
void integrateField(ConstImageView src, ConstImageView field, const FieldBlurParams& params, ImageView dst,
                    PixelRect region = {});

/// The field of `annotations` on a width × height photo as streamlines for a person to read
/// (the studio's overlay): diffused at a quarter of the size (only directions are drawn), one
/// line seeded every `spacingPx` inside `region` (empty: the whole photo), traced a few steps
/// each way re-reading the direction, in photo pixels, ending where the motion goes. Lines
/// shorter than three points (no motion there) are left out. Errors: none but cancellation.
Expected<std::vector<Polyline>> fieldStreamlines(int width, int height, std::span<const FieldAnnotation> annotations,
                                                PixelRect region = {}, float spacingPx = 24.0f);

/// Largest |M| over the field (px).
float maxFieldLength(ConstImageView field, PixelRect region = {});

}  // namespace tl::motionblur
