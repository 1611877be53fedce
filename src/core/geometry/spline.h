#pragma once
// Centripetal Catmull-Rom splines through control points, flattened to polylines.
//
// Span k runs from P[k] to P[k+1] and is shaped by P[k−1] and P[k+2]. Knots follow the
// centripetal parameterization t[i+1] = t[i] + |P[i+1] − P[i]|^0.5 (Yuksel, Schaefer & Keyser
// 2011, "Parameterization and applications of Catmull-Rom curves"); the point at t is the
// Barry–Goldman pyramid of linear interpolations. Centripetal knots give no cusps or
// self-intersections inside a span and follow the control polygon tightly, which is what a user
// drawing a lasso or a motion path through clicked points expects; uniform Catmull-Rom loops at
// uneven spacing. Open curves get phantom end points P[−1] = 2P[0] − P[1] and
// P[n] = 2P[n−1] − P[n−2] (the end spans start straight towards their neighbour); closed curves
// wrap. Consecutive duplicate points are merged first (a zero knot interval is undefined).
//
// Units are pixels. Every control point is a vertex of the flattened polyline, exactly.
#include <span>

#include <glm/vec2.hpp>

#include "core/geometry/polyline.h"

namespace tl {

struct SplineSampling {
    /// Flatten until no point of the curve is farther than this from the polyline (pixels).
    float maxDeviationPx = 0.1f;
    /// When > 0, instead: each span is cut into pieces of equal arc length no longer than this
    /// (pixels); the control points stay vertices.
    float stepPx = 0.0f;
    /// Closed curve: a span from the last control point back to the first; the polyline ends
    /// with the first point again.
    bool closed = false;
};

/// The point of span k (0 ≤ k < spanCount) at u ∈ [0, 1] (u maps linearly to the span's knot
/// interval, so u = 0 is P[k] and u = 1 is P[k+1]). `ctrl` must hold no consecutive
/// duplicates (see removeDuplicates) and at least two points.
glm::vec2 catmullRomPoint(std::span<const glm::vec2> ctrl, bool closed, int k, float u);

/// Number of spans: n − 1 open, n closed (n ≥ 3), 0 for fewer than two points.
int catmullRomSpanCount(int pointCount, bool closed);

/// The flattened curve. 0 points → empty; 1 point → that point; 2 points → the segment.
Polyline sampleCatmullRom(std::span<const glm::vec2> ctrl, const SplineSampling& s = {});

/// A path through `ctrl` (open) that is curved only at some points — a pen tool's corner and
/// smooth points: a span with a curved end point follows the Catmull-Rom curve of all the
/// control points (flattened as sampleCatmullRom does, `s.closed` ignored), a span between two
/// corner points stays a straight segment. `curved` holds indices into `ctrl`; every control
/// point is a vertex of the result; none curved → `ctrl` itself (duplicates merged).
Polyline sampleCatmullRomAt(std::span<const glm::vec2> ctrl, std::span<const int> curved, const SplineSampling& s = {});

}  // namespace tl
