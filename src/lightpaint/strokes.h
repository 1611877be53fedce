#pragma once
// Strokes and drawings as point lights (dissertation 2.3.3): a stroke is approximated by point
// lights along it and their lighting images summed (light transport is linear).
//
// Sampling: the path (the control points joined, or a centripetal Catmull-Rom spline through
// them, core/geometry/spline.h) is resampled every spacing_px of arc length; every sample gets
// the control points' properties interpolated linearly in arc length (colour gradients,
// intensity, thickness, depth). A sample's emission is intensity × colour, in units of one
// captured frame's light; a speed-sensitive stroke multiplies it by the dwell time there
// (the time between the half-way points to its neighbours, from the points' "t") × speed_fps,
// so a slowly drawn part is brighter, as in a real exposure.
//
// The visible trail (the synthetic light source replacing the captured one): each segment
// between samples drawn anti-aliased (core/geometry/raster.h) with the samples' thickness, its
// value colour × trail (linear; the stroke's intensity sets the light it casts, not how bright
// the source itself looks, which saturates in a real exposure), combined by max so overlapping
// segments do not double.
//
// Drawings: a bitmap (read, resized to the placement) or an SVG (core/io/svg.h, rasterized at
// the placement's size); every step_px-th pixel whose value × alpha exceeds the threshold is a
// light of emission intensity × colour × value(linear) × alpha × step² (a pixel-light stands for
// its step × step block); the drawing itself (value × tint × trail) is added to the trail.
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "core/geometry/polyline.h"
#include "lightpaint/document.h"

namespace tl::lightpaint {

struct LightSample {
    glm::vec2 position{0.0f};
    glm::vec3 emission{1.0f};  // the light it casts (frames of exposure, RGB)
    glm::vec3 color{1.0f};     // its tint (the visible trail's colour)
    float thickness = 0.0f;
    float depth = 0.0f;  // 0: none (2D)
    float trail = 0.0f;  // visible brightness factor
    bool operator==(const LightSample&) const = default;
};

/// The stroke's path (polyline through the points, or the flattened spline) and the arc length
/// of every control point on it.
Polyline strokePath(const Stroke& s, std::vector<float>* controlLengths = nullptr);

/// Point lights along a stroke.
std::vector<LightSample> sampleStroke(const Stroke& s);

/// `count` point lights between arc-length fractions u0 and u1 of the stroke (animation), each
/// with 1/count of the stroke's emission there.
std::vector<LightSample> sampleStrokeRange(const Stroke& s, float u0, float u1, int count);

/// Draw the samples' visible trail into rgb (Float RGB), combining by max.
void drawTrail(std::span<const LightSample> samples, ImageView rgb);

/// Point lights of a drawing (its file resolved by the caller) and its visible image, added to
/// trail (Float RGB, the frame's size).
Expected<std::vector<LightSample>> sampleDrawing(const Drawing& d, const std::string& resolvedPath, int width,
                                                 int height, ImageView trail);

}  // namespace tl::lightpaint
