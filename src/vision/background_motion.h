#pragma once
// Background (camera) motion between two frames: a homography H with x_B ~ H x_A (homogeneous
// pixel coordinates, pixel centres at integers) from feature matches with RANSAC, ignoring the
// objects' masks. Retime uses it to align frames of panning footage before it copies background
// from another moment into a mismatch (chapter 5.3.3: "static background can be filled with
// still content from a different frame") — without alignment the copied background is off by
// the pan.
//
// Steps, on the 8-bit grey frames flow.h makes (sRGB-encoded luma):
//  1. ORB features outside the masks (dilated by maskMarginPx), matched both ways by Hamming
//     distance with Lowe's ratio test; RANSAC (ransacThresholdPx) gives a first H. ORB makes the
//     match robust to large motion, but its keypoints sit on a pyramid grid (about ±0.5 px).
//  2. Refinement: Shi–Tomasi corners of A outside the masks are tracked into B by pyramidal
//     Lucas–Kanade starting at H's prediction (21×21 windows, which stay off the grown masks in
//     both frames), kept when tracking back lands within 0.5 px of the start; RANSAC with refineThresholdPx and a
//     Levenberg–Marquardt fit on the inliers gives the final H (sub-pixel).
// rmsResidualPx is √(mean |H x_A − x_B|²) over the final inliers.
#include <opencv2/core.hpp>

#include "core/document/fields.h"
#include "core/error.h"
#include "core/image/image.h"
#include "core/progress.h"

namespace tl::vision {

struct BackgroundMotionParams {
    int maxFeatures = 3000;          // ORB keypoints per frame
    float ratio = 0.8f;              // Lowe's ratio test on the two nearest descriptors
    float ransacThresholdPx = 3.0f;  // step 1
    int maskMarginPx = 8;            // masks grow by this before they exclude features
    int refineCorners = 2000;        // step 2's corners (0: no refinement)
    float refineThresholdPx = 1.0f;  // step 2's RANSAC threshold
    int minInliers = 15;             // fewer: an error (no reliable background)
    bool operator==(const BackgroundMotionParams&) const = default;
};

template <class V, FieldsOf<BackgroundMotionParams> Self>
void visitFields(V& v, Self& p) {
    v.field("max_features", p.maxFeatures, Range{50, 100000}, "ORB keypoints per frame");
    v.field("ratio", p.ratio, Range{0.3f, 1.f}, "Ratio test: best match over second best descriptor distance");
    v.field("ransac_threshold_px", p.ransacThresholdPx, Range{0.1f, 50.f}, "Inlier distance of the first fit (px)");
    v.field("mask_margin_px", p.maskMarginPx, Range{0, 200}, "Growth of the object masks before they exclude features (px)");
    v.field("refine_corners", p.refineCorners, Range{0, 100000}, "Corners tracked to refine the fit (0: none)");
    v.field("refine_threshold_px", p.refineThresholdPx, Range{0.1f, 20.f}, "Inlier distance of the refined fit (px)");
    v.field("min_inliers", p.minInliers, Range{4, 100000}, "Fewest background inliers accepted");
}

struct BackgroundMotion {
    cv::Matx33d homography = cv::Matx33d::eye();  // A → B, normalized so h33 = 1
    int matches = 0;        // candidate correspondences of the final fit
    int inliers = 0;        // of them, within the final threshold
    double rmsResidualPx = 0.0;
    bool refined = false;   // step 2 ran and was kept
};

/// H from a to b. Frames: linear float/half with 1, 3 or 4 channels, or 8-bit grey codes, of
/// one size. Masks (optional, empty views for none): 1-channel U8 (non-zero is an object) or
/// float (> 0.5), of the frames' size; maskA excludes features of a, maskB matches landing on
/// b's objects. An error when fewer than minInliers background points agree.
Expected<BackgroundMotion> estimateBackgroundMotion(ConstImageView a, ConstImageView b, ConstImageView maskA,
                                                    ConstImageView maskB, const BackgroundMotionParams& p,
                                                    Progress& progress);

/// `image` (in A's frame) moved into B's frame by H (A → B): out(x) = image(H⁻¹ x), bilinear,
/// width × height. Float result (half is converted). When `coverage` is given it receives a U8
/// mask, 255 where H⁻¹ x falls inside the image.
Image alignByHomography(ConstImageView image, const cv::Matx33d& homography, int width, int height,
                        Image* coverage = nullptr);

}  // namespace tl::vision
