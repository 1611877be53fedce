#pragma once
// "Drag to retime" (dissertation 5.3.2: "after clicking on an object, the mouse movement
// direction is compared to the optical flow to define, together with moving distance, the
// parameters ρ and δ"). The object's motion v at the grabbed moment is the mean forward optical
// flow over its mask (input frame round(τ_o(t)) to the next, px per frame). A drag by offset d
// moves the object k = (d·v)/|v|² frames along its own path — the part of the drag across the
// path is ignored, and a drag mostly across it (|cos| < minAlignment) is refused. v is measured
// as the displacement of the mask's centroid (the mean of the object's motion field; a DIS mean
// over the mask came out 20 % short, its boundary smoothing mixing in the background). One sample at
// output frame t0 gives the shift: the new key at t0 has δ = τ_old(t0) − t0 + k, ρ unchanged.
// Samples at several output frames (the user drags while the clip plays) give k(t) fitted by a
// line a + b (t − t0) in least squares: δ = τ_old(t0) − t0 + a, ρ = ρ_old + b.
#include <span>

#include <glm/vec2.hpp>

#include "retime/composite.h"

namespace tl::retime {

struct DragSample {
    double t = 0;            // output frame
    glm::vec2 offset{0, 0};  // drag offset from the grab point (px)
};

struct DragResult {
    TimeKey key;             // the key to set at the first sample's frame
    glm::vec2 motion{0, 0};  // v (px per frame)
    double alignment = 0;    // cos of the angle between drag and motion (mean over samples)
};

/// The object's mean motion from input frame f to f + 1: its mask centroid's displacement (px).
Expected<glm::vec2> objectMotion(RetimeScene& scene, int object, int f, Progress& progress);

/// δ, ρ from a drag (see the header comment); an error when the object does not move at the
/// grabbed frame or the drag runs across its motion.
Expected<DragResult> retimeFromDrag(RetimeScene& scene, int object, std::span<const DragSample> samples,
                                    Progress& progress, double minAlignment = 0.5);

}  // namespace tl::retime
