#pragma once
// Motion PSFs and their convolution (dissertation 3.3.2, "Uniform Motion Blur").
//
// A PSF is a small kernel over integer displacements d; blurring is the convolution
//     out(p) = Σ_d K(d) · in(p − d)
// so a tap at d = (5, 0) moves content 5 px to the right. Displacements are those of the object
// during the exposure relative to where the photo shows it (its trajectory).
//
// Linear motion, Matlab fspecial('motion') convention, which the text cites: for a segment a→b
// of length L, each integer displacement gets 1 − distance(d, s) clamped to [0, 1], where s is
// the segment shortened by half a pixel at each end (length L − 1, fspecial's "half = (len−1)/2"),
// searched over the segment's bounding box grown by `growPx` (the text: "extended by two
// pixels"), then normalized to sum 1. As in fspecial, a pixel at least half the segment's length
// from its middle is measured to the nearer end point (this differs from the segment distance
// only for off-line pixels beside the ends, e.g. two taps of a 45° motion of length 3). An axis-aligned L = 10 motion gives 9 full taps and two
// half taps; a segment of L ≤ 1 is a point, and a == b at an integer displacement a Dirac.
// Paths are the union of their segments (distance to the nearest one), shortened at the path's
// two ends only.
//
// Anchors: the photo shows the object at the start (trajectory 0 → v), the middle (−v/2 → v/2,
// the default) or the end (−v → 0) of its exposure.
//
// Convolution is separable by kernel rows: a line kernel has ~2 non-zero taps per row, so each
// kernel row is a short run of taps, applied as a vectorizable weighted sum of shifted rows of
// an edge-replicated copy of the source. Cost is proportional to the number of non-zero taps
// (≈ 2L for any angle), never to the kernel's bounding box. Borders replicate the edge pixel
// (content continues outside the frame). Images are Float, 1–4 channels, linear light.
// convolveDirect is the plain 2D loop over every tap, the reference the tests compare against.
#include <span>
#include <vector>

#include <glm/vec2.hpp>

#include "core/document/fields.h"
#include "core/geometry/polyline.h"
#include "core/geometry/raster.h"
#include "core/image/image.h"

namespace tl::motionblur {

enum class Anchor { Start, Middle, End };

struct PsfParams {
    float growPx = 2.0f;
    bool operator==(const PsfParams&) const = default;
};

template <class V, FieldsOf<PsfParams> Self>
void visitFields(V& v, Self& p) {
    v.field("grow_px", p.growPx, Range{0.f, 8.f}, "Kernel margin (px)");
}

/// Taps over displacements: taps[row · width + col] is the weight of d = (col − originX,
/// row − originY).
struct Kernel {
    int width = 1, height = 1;
    int originX = 0, originY = 0;
    std::vector<float> taps{1.0f};

    float at(int dx, int dy) const;
    float sum() const;
    /// Largest |d| of a non-zero tap (px).
    float reach() const;
    bool isDirac() const;
    /// Σ_d K(d) · d: where the kernel's mass sits.
    glm::vec2 centroid() const;
};

/// PSF of the segment a→b of displacements (see the header comment).
Kernel psfFromSegment(glm::vec2 a, glm::vec2 b, const PsfParams& p = {});
/// PSF of a displacement path (union of its segments); one point → that point's cone, none → Dirac.
Kernel psfFromPath(std::span<const glm::vec2> path, const PsfParams& p = {});
/// The trajectory of a motion `path` (displacements relative to its first point) anchored
/// where the photo shows the object: start (as is), middle (minus the point at half its arc
/// length) or end (minus its last point).
Polyline anchorTrajectory(std::span<const glm::vec2> relativeToStart, Anchor anchor);
/// The kernel shifted by an integer displacement (content moves by `shift`).
Kernel shifted(const Kernel& k, int dx, int dy);

/// dst = K ∗ src inside `region` (clipped to the image; empty = the whole image); dst is left
/// as it was outside. src and dst: Float, same size and channels (1–4), distinct images.
void convolve(ConstImageView src, const Kernel& k, ImageView dst, PixelRect region = {});
/// The same, one tap at a time over the kernel's whole box with clamped reads: the reference.
void convolveDirect(ConstImageView src, const Kernel& k, ImageView dst, PixelRect region = {});

}  // namespace tl::motionblur
