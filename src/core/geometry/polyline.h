#pragma once
// Polylines in image coordinates (pixels; x right, y down; pixel (i, j) covers [i, i+1) × [j, j+1),
// its centre at (i + 0.5, j + 0.5)). Arc length s runs from 0 at the first point to
// length(p) = Σ |p[k+1] − p[k]| at the last; pointAtLength interpolates linearly inside the
// segment that contains s. Resampling by arc length gives points equally spaced along the curve
// (not in x or y), which is what strokes, motion paths and brush dabs need: a stroke drawn
// slowly and one drawn fast give the same samples.
//
// Lengths are accumulated in double so that long paths with many tiny segments stay exact to
// float precision.
#include <span>
#include <vector>

#include <glm/vec2.hpp>

namespace tl {

using Polyline = std::vector<glm::vec2>;

/// Σ |p[k+1] − p[k]|; 0 for fewer than two points.
float polylineLength(std::span<const glm::vec2> p);

/// Arc length at every point: s[0] = 0, s[k] = s[k−1] + |p[k] − p[k−1]|.
std::vector<float> cumulativeLengths(std::span<const glm::vec2> p);

/// The point at arc length s, clamped to [0, length]; {} for an empty polyline.
glm::vec2 pointAtLength(std::span<const glm::vec2> p, float s);

/// Unit tangent at arc length s (direction of the segment containing s); {} when undefined
/// (fewer than two distinct points).
glm::vec2 tangentAtLength(std::span<const glm::vec2> p, float s);

/// Points at arc lengths 0, step, 2·step, … and always the last point, so the spacing is `step`
/// except for the last interval, which is in (0, step]. Fewer than two points or a zero length
/// returns the input; step <= 0 returns the input.
Polyline resampleByLength(std::span<const glm::vec2> p, float step);

/// The part of the polyline between arc lengths s0 <= s1: the points at s0 and s1 (clamped to the
/// ends) and every vertex strictly between them.
Polyline subPolyline(std::span<const glm::vec2> p, float s0, float s1);

/// `count` points equally spaced along the polyline from the first to the last point
/// (count >= 2; count == 1 gives the first point; 0 gives none).
Polyline resampleCount(std::span<const glm::vec2> p, int count);

/// Consecutive points closer than `epsilon` merged (the first of a run is kept, and the last
/// point of the input is kept).
Polyline removeDuplicates(std::span<const glm::vec2> p, float epsilon = 1e-6f);

/// Distance from q to the segment a–b (to a when a == b).
float distanceToSegment(glm::vec2 q, glm::vec2 a, glm::vec2 b);

/// Distance from q to the nearest segment of the polyline (to the point for one point;
/// +infinity for none).
float distanceToPolyline(glm::vec2 q, std::span<const glm::vec2> p);

}  // namespace tl
