#pragma once
// Occlusion-correct motion blur of a layered photo (dissertation 3.3.2, "Composing Fore and
// Background" and "Handling Disocclusions"), in linear light.
//
// Objects O_0 (the background) … O_n are ordered back to front; `depth` gives each pixel's
// object. For each object in turn, with B_0 = 0:
//   1. I_k, M_k: the photo's pixels of O_k and its 0/1 mask (premultiplied RGB plus alpha);
//   2. disocclusions: O_k is extended beneath the nearer objects O_j (j > k), within the reach
//      of the blurs, by an exemplar fill (RevealedFill::Patch, the default: vision/patch_inpaint.h
//      from O_k's own pixels around, never the nearer objects') or by the mirror
//      ("ping-pong") inpainting of the text: from a pixel p of a nearer object, walk one pixel
//      at a time along the motion direction d of O_k (of O_j's when O_k is static) towards O_k;
//      after a steps inside the nearer objects, the run of O_k pixels that follows is mirrored
//      back: p takes the value a − 1 pixels into the run — the pixel at which the text's counter
//      (+1 inside O_j, −1 outside) returns to zero. Where the run is cut short (by a nearer
//      object O_l or anything else) the index reflects back and forth inside it (ping-pong,
//      the text's reversal of d). Only pixels within the reach of the blurs (O_k's and the
//      nearer objects' kernel radii + 2 px) are filled, found with a distance transform;
//   3. B_{k+1} = psf ∗ (M_k I_k) + (1 − psf ∗ M_k) B_k, one alpha per channel for a Harris
//      shutter, the multi-directional field walk (fields.h) in place of the kernel for a field;
//   4. a motion trail puts the sharp object over its own blur: B ← o·M_k I_k + (1 − o·M_k) B.
// B carries its alpha; the result is B / alpha where alpha < 1 (a disocclusion the inpainting
// could not reach shows the average of what covers it instead of a dark halo).
//
// Each object's work is confined to its bounding box grown by the fill depth and its blur
// reach, so cost follows the objects' sizes, not the photo's.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "core/error.h"
#include "core/image/image.h"
#include "core/progress.h"
#include "gpu/context.h"
#include "motionblur/document.h"
#include "motionblur/fields.h"
#include "motionblur/kernels.h"

namespace tl::motionblur {

struct LayerObject {
    /// The blur: kernels[0..2] per colour channel (all equal unless a Harris shutter).
    std::array<Kernel, 3> kernels;
    /// Non-empty: a multi-directional field (Float 2 channels, photo size) used instead.
    Image field;
    FieldBlurParams fieldParams;
    /// Unit direction for the inpainting walk; zero for a static object (a field object
    /// uses its field's direction at the pixel).
    glm::vec2 direction{0.0f};
    bool trail = false;
    float trailOpacity = 1.0f;

    bool moving() const;
    /// Radius of the blur (px).
    float reach() const;
};

struct CompositeInput {
    ConstImageView photo;                 // Float, 3 channels, linear light
    const std::vector<std::uint16_t>* depth = nullptr;  // per pixel, the object's index
    std::vector<LayerObject> objects;     // back to front; [0] is the background
    bool inpaint = true;                  // false: the text's "assume disoccluded pixels are black" ablation
    RevealedFill fill = RevealedFill::Patch;
    /// When set, kernel blurs run on the GPU twin (gpu_convolve.h) over the whole image; the
    /// field walk, inpainting and compositing stay on the CPU.
    gpu::Context* gpu = nullptr;
};

/// The composite (Float, 3 channels, linear). Errors: cancellation, a GL failure of the GPU path.
Expected<Image> compositeLayers(const CompositeInput& in, Progress& progress);

/// The inpainting step alone (2 above) for object k: `premult` (Float 4 channels, photo size,
/// holding M_k I_k and M_k) gets the mirrored values and alpha 1 at the pixels it fills.
/// Returns the number of pixels filled.
int mirrorInpaint(const CompositeInput& in, int k, ImageView premult);

/// The same step by exemplar inpainting: every pixel of a nearer object within the blurs' reach
/// of O_k is filled from patches of O_k's pixels around it. Falls back to mirrorInpaint when O_k
/// has no whole patch near the hole. Returns the number of pixels filled.
int patchFill(const CompositeInput& in, int k, ImageView premult, Progress& progress);

}  // namespace tl::motionblur
