#pragma once
// Effects on top of the motion blur (dissertation 3.4 and 3.5):
//
// HDR hallucination (3.4.1). In a user's rectangle, encoded values x above t (the camera's
// clipping, DESIGN.md: thresholds apply to encoded values) are expanded from [t, 1] to
// [t, t·2^T] by f(x) = t · pow(1 + (x − t)/(1 − t), T) (t = 0.98, T = 2 by default). The photo is
// processed in linear light, so the expansion is applied as the gain f(x)/x on the linearized
// value: a clipped headlight (x = 1) carries 3.92× its energy into the blur.
//
// Harris shutter (3.4.2). Green is the reference: the object where the photo shows it (a Dirac
// at the trajectory's anchor). Red and blue follow half of the motion each, in opposite
// directions: red the trajectory from its middle back to its start, blue from the middle to its
// end, so red's mass sits v/4 behind and blue's v/4 ahead for a vector v (middle anchor).
//
// Reflections (3.5, Fig. 3.24). A mirror axis through two points maps an object's motion onto
// its reflection: points reflect across the axis, displacements reflect across its direction.
#include <array>
#include <span>

#include <glm/vec2.hpp>

#include "core/color/transfer.h"
#include "core/geometry/raster.h"
#include "core/image/image.h"
#include "motionblur/kernels.h"

namespace tl::motionblur {

/// f(x) for x > t, else x.
float hdrExpand(float x, float t, float T);

struct HdrBox {
    PixelRect rect;
    float t = 0.98f;
    float T = 2.0f;
};

/// The photo in linear light (Float, 3 channels; a 1-channel photo is replicated, alpha
/// dropped) with the HDR boxes expanded.
Image linearizeWithHdr(ConstImageView encoded, const ColorSpace& cs, std::span<const HdrBox> boxes);

/// Red, green and blue kernels of a Harris shutter for a trajectory (anchored displacements).
std::array<Kernel, 3> harrisKernels(std::span<const glm::vec2> trajectory, const PsfParams& p = {});

struct Axis {
    glm::vec2 a{0.0f}, b{1.0f, 0.0f};
};
glm::vec2 reflectPoint(glm::vec2 p, const Axis& axis);
glm::vec2 reflectVector(glm::vec2 v, const Axis& axis);

}  // namespace tl::motionblur
