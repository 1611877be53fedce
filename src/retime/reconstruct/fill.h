#pragma once
// Mismatch reconstruction (dissertation 5.3.3): tools that build an image R of content for the
// holes of an output frame, blended into them with the modified Poisson fill of the solvers
// (solvers/poisson.h: the fill is R plus a smooth correction that meets the frame at the hole's
// boundary).
//
//  - Temporal fill: each hole pixel takes the background of the nearest input frame (searching
//    t±1, t±2, … up to a distance) in which that pixel is background, that frame aligned to t by
//    the background homography (vision/background_motion.h; the identity with static_camera).
//  - Patch copy: R(p) = V(src_frame)(p + offset).
//  - Anchor points: pairs (destination in this frame, source at another place and time) give
//    offsets (o, s) = (src − dst, src_frame − t) at the destination pixels; the solvers' multigrid
//    diffusion (solvers/diffusion.h, converged) spreads them into a dense map D, and
//    R(p) = V(t + round(s(p)))(p + o(p)) (bilinear). One translation everywhere is a patch copy.
//  - Valid pixels: a tool copies only source pixels that are background (A_B ≥ ½ in the source
//    frame) or, with valid "object", pixels of the chosen object (its mask ≥ ½); others stay
//    holes for the next tool.
//  - Propagation to frames after the annotated one: as-is; by optical flow (the region and the
//    anchors' destinations move with the mean forward flow — the region's for patches, a 5×5
//    window's for each anchor — accumulated frame by frame); or following the region's lasso
//    keys (the region is the keyed lasso; anchors move with its centroid).
// Tools apply in document order; the automatic temporal fill takes what is left.
#include <map>
#include <utility>

#include "retime/composite.h"

namespace tl::retime {

/// Background homographies between frames (identity for a static camera): consecutive frames are
/// matched once each (vision/background_motion.h, the objects' masks excluded) and the steps are
/// chained, H(a→b) = H(b−1→b) ⋯ H(a→a+1), inverted for b < a.
class BackgroundAligner {
public:
    BackgroundAligner(RetimeScene& scene, bool staticCamera) : m_scene(scene), m_static(staticCamera) {}
    /// H with x_to ~ H x_from.
    Expected<cv::Matx33d> homography(int from, int to, Progress& progress);
    /// `image` of frame `from` moved into frame `to` (coverage: 255 where defined).
    Expected<Image> align(ConstImageView image, int from, int to, Image* coverage, Progress& progress);

private:
    RetimeScene& m_scene;
    bool m_static;
    std::map<std::pair<int, int>, cv::Matx33d> m_cache;
};

struct FillResult {
    Image content;  // R: float, the frame's channels
    Image filled;   // U8 255 where R is defined
};

/// The temporal fill of the pixels of `holes` (U8) in output frame t.
Expected<FillResult> temporalFill(RetimeScene& scene, BackgroundAligner& aligner, int t, ConstImageView holes,
                                  int maxDistance, ValidPixels valid, int validObject, Progress& progress);

/// Patch copy into the pixels of `region` (U8): R(p) = V(srcFrame)(p + offset) where valid.
Expected<FillResult> patchFill(RetimeScene& scene, ConstImageView region, int srcFrame, glm::vec2 offset,
                               ValidPixels valid, int validObject, Progress& progress);

struct AnchorPoint {
    glm::vec2 dst, src;
    int srcFrame = 0;
};

/// The dense offset map D (3 channels: o_x, o_y, s) diffused from the anchors for frame t.
Expected<Image> anchorOffsets(int width, int height, int t, const std::vector<AnchorPoint>& anchors, Progress& progress);

/// Anchor-point fill of the pixels of `region` (U8) in output frame t.
Expected<FillResult> anchorFill(RetimeScene& scene, ConstImageView region, int t, const std::vector<AnchorPoint>& anchors,
                                ValidPixels valid, int validObject, Progress& progress);

/// The mean forward flow (t−1 → t) over the pixels of a U8 region, or over a 5×5 window at p.
Expected<glm::vec2> meanFlow(RetimeScene& scene, int from, ConstImageView region, Progress& progress);
Expected<glm::vec2> meanFlowAt(RetimeScene& scene, int from, glm::vec2 p, Progress& progress);

/// A fill tool's region and anchors at output frame t (after propagation); nullopt when the tool
/// does not apply to t.
struct PlacedFill {
    Image region;  // U8; empty: every hole
    std::vector<AnchorPoint> anchors;
    glm::vec2 offset{0, 0};
};
Expected<std::optional<PlacedFill>> placeFill(RetimeScene& scene, const Fill& f, int t, Progress& progress);

/// Output frame t, complete: the composite, every fill tool, the automatic temporal fill,
/// the Poisson blend of R into the holes, then the shutter objects.
Expected<Image> renderFrame(RetimeScene& scene, BackgroundAligner& aligner, int t, Progress& progress,
                            Image* holesOut = nullptr);

}  // namespace tl::retime
