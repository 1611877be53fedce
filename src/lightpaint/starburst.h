#pragma once
// Lens flare / starburst (dissertation 2.3.3 "Extensions", after Ritschel et al. 2009): the
// far-field (Fraunhofer) diffraction pattern of the aperture is the squared magnitude of its
// Fourier transform. The aperture is a regular polygon of `blades` sides (a stopped-down iris)
// of radius 1/8 of a 256² grid, rotated by rotationDeg; |FFT|² is centred, resampled to a
// (2·sizePx + 1)² kernel, its central 3×3 core removed (the undiffracted light is already the
// trail) and normalized to sum 1. The flare is strength × (kernel ∗ light), the light being the
// visible trail image, added to the render. The spikes run perpendicular to the blades' edges
// (for a hexagon with a vertex at 0°: at 30°, 90°, 150°, ...); an even blade count gives
// `blades` spikes, an odd one 2·blades (as real irises do).
#include "core/image/image.h"
#include "lightpaint/document.h"

namespace tl::lightpaint {

/// The kernel (1 channel Float, (2·size+1)², sums to 1).
Image starburstKernel(const Starburst& s);

/// out (Float RGB) += strength × (kernel ∗ light).
void addStarburst(ConstImageView light, const Starburst& s, ImageView out);

}  // namespace tl::lightpaint
