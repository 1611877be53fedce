#pragma once
// The painting as a weighted sum of lighting images (dissertation 2.3.3, "exploit the linearity
// of light transport"):  P(x, y) += Σ_i a_i(x) · L_i(x, y), per channel, a_i from Relighter.
// Incremental: adding a stroke adds only its own coefficients' images; removing one adds them
// with the opposite sign. Each row is processed once for all images of a call (the row of P
// stays in cache while every L_i's row streams through once); half samples are converted with
// F16C when the processor has it. Rows are split across threads; the result is the same for
// any thread count (each pixel sums its images in the same order, sorted by image index).
// Compressed lighting images (bundle version 2) are decoded once into the frame cache and summed
// from there, in groups the cache can hold, so the loop is the same for both versions.
//
// twin: shaders/lightpaint/accumulate.comp (AccumulatePass below): the same sum on a GPU,
// images uploaded into a texture array in batches.
#include <memory>

#include "core/error.h"
#include "core/image/image.h"
#include "gpu/context.h"
#include "lightpaint/capture/bundle.h"
#include "lightpaint/relight/relighter.h"

namespace tl::lightpaint {

/// acc (Float RGB, the bundle's size) += Σ_i c_i(x) · L_i. Errors: a lighting image that
/// cannot be decoded (acc then holds the images before it: the caller starts again).
Status accumulate(const CaptureBundle& bundle, const Coefficients& c, ImageView acc);

/// The same on the GPU (the context current). Errors: GL failures.
Status accumulateGpu(gpu::Context& context, const CaptureBundle& bundle, const Coefficients& c, ImageView acc);

}  // namespace tl::lightpaint
