#pragma once
// Object masks through a clip (dissertation 5.3.1). The text selects an object with a rectangle
// on the frame where it appears and lets a neural tracker (SiamMask) segment the following
// frames; timelight cannot ship one, so the default propagator is classical and sits behind an
// interface (MaskPropagator) so a learned one can be added:
//
//  1. First frame: the vision layer's GrabCut (vision/segmentation.h) from the rectangle and the
//     user's scribbles.
//  2. Each next frame t from t−1, on a crop around the object (its box grown by marginPx and by
//     the tracker's box) reduced until its long side is at most workSidePx:
//       - DIS flow both ways between the crops (vision/flow.h); the mask of t−1 is warped onto t
//         with the backward flow, W(q) = M_{t−1}(q + G(q)) (bilinear);
//       - the forward–backward check marks where the flow cannot be trusted;
//       - a graph cut re-decides a band of ±bandPx (full-resolution px) around W's 0.5
//         boundary, up to reachPx outside W, and every pixel where the check fails (there the
//         warp has no answer — background an object uncovers — and W's prior is neutral); the
//         rest of the crop keeps W's label. Its data term adds up, in nats:
//           · colour: histograms per horizontal strip of the object's box (colourStrips), the
//             object's from the first frame, the background's from the first frame mixed with
//             this frame's ring around W — the head is told from the banner, the black shorts
//             from the dark wall, the legs from the clay, each where they meet;
//           · shape: W as a prior, fading with the distance outside W (priorDecayPx), so a part
//             the warp lost can come back, and a bias for the object (foregroundBias);
//           · movement: the flow's residual against the background's motion (a homography, or
//             the local background flow where a plane does not fit it) speaks for the object
//             where the colour agrees and the flow is trusted; a pixel whose colour the
//             background's motion explains (photometric check) speaks for the background —
//             pixel-exact where the flow of a fast leg bleeds onto the clay;
//         and GrabCut's contrast-sensitive smoothness;
//       - the result is brought back to full size (guided filter), thresholded at 0.5, and
//         connected components that do not touch the warped interior are dropped.
//     What is stored grows by edgeSpreadPx (spreadMask): the object takes its mixed edge
//     pixels along; the propagation itself carries the tight mask.
//  3. Re-anchoring (off by default, `tracker`): a bounding-box tracker (OpenCV contrib's CSRT) follows the object; when the
//     box of the propagated mask overlaps the tracker's box by less than driftIou (IoU), the
//     flow has drifted: the frame is segmented again with GrabCut inside the tracker's box, the
//     warped mask giving the probable labels, and the tracker restarts from the new mask's box.
//
// Masks are 1-channel U8, 255 on the object. Frames are linear light (float or half, 3 or 4
// channels), converted to sRGB codes for colour models and to flowGrey() for the flow.
#include <cstdint>
#include <memory>
#include <vector>

#include "core/document/fields.h"
#include "core/error.h"
#include "core/image/image.h"
#include "core/progress.h"
#include "vision/flow.h"
#include "vision/segmentation.h"

namespace tl::retime {

struct PropagationParams {
    vision::DisPreset flowPreset = vision::DisPreset::Medium;
    int workSidePx = 320;     // long side of the reduced crop the refinement runs on
    int marginPx = 40;        // crop = object box grown by this (full-resolution px)
    int bandPx = 10;          // half-width of the re-decided band (full-resolution px)
    int grabCutIterations = 2;  // re-anchoring's GrabCut
    float smoothness = 50.0f;   // γ of the band's graph cut (GrabCut's)
    float priorWeight = 2.0f;   // weight of the warped mask's −log prior against the colour term
    bool boxGrabCut = false;     // refine by GrabCut in the warped box seeded by its interior (else the band cut)
    float hybridReachPx = 0.0f; // > 0: output adds box GrabCut's result within this reach of the band cut (state stays the band cut)
    bool localBackground = true;  // the background colours also from this frame's ring around the warped mask
    bool dropRevealed = false;   // the warped mask is 0 where the forward-backward check fails
    float growPx = 0.0f;        // the warped mask grows by this before the refinement (px)
    float foregroundBias = 2.5f; // subtracted from the foreground's data term (nats): > 0 keeps thin parts
    float colourRate = 0.0f;    // how fast the colour histograms follow the latest frames (0: the first frame's)
    int colourStrips = 8;       // colour models per horizontal strip of the object's box (1: one for the whole object)
    float reachPx = 30.0f;      // how far outside the warped mask the cut may add pixels (px; at least bandPx)
    float priorDecayPx = 40.0f; // outside the warped mask the prior fades over this distance (px; 0: the band's blur only)
    float motionWeight = 3.0f;  // evidence of moving unlike the background, per residual unit (0: off)
    float motionFloorPx = 1.0f; // smallest residual against the background's motion that counts as moving (px)
    float motionLocalPx = 50.0f; // reach of the local background motion (Gaussian σ, px; 0: the homography only)
    float photoWeight = 6.0f;   // evidence of a pixel the background's motion explains (0: off)
    float photoTolerance = 20.0f; // colour difference (sRGB codes) below which the background's motion explains a pixel
    float edgeSpreadPx = 4.0f;  // the stored masks grow by this: the object takes its mixed edge pixels along (px)
    float flowBoundaryPx = 0.0f; // reach of the flow's motion-boundary refinement (vision/flow.h; full-resolution px, 0: off)
    float flowCheckPx = 2.0f; // forward–backward error above which the flow is not trusted (px)
    bool tracker = false;     // re-anchor with CSRT (off by default: on tennis one re-anchor lost more than it saved)
    float driftIou = 0.2f;    // IoU of mask box and tracker box below which the flow has drifted
    vision::SegmentationParams segmentation;  // the first frame's
    bool operator==(const PropagationParams&) const = default;
};

template <class V, FieldsOf<PropagationParams> Self>
void visitFields(V& v, Self& p) {
    v.choice("flow_preset", p.flowPreset,
             {{"ultrafast", vision::DisPreset::UltraFast}, {"fast", vision::DisPreset::Fast},
              {"medium", vision::DisPreset::Medium}},
             "DIS preset of the mask-warping flow");
    v.field("work_side_px", p.workSidePx, Range{64, 4096}, "Long side of the reduced crop the refinement runs on (px)");
    v.field("margin_px", p.marginPx, Range{0, 1000}, "Growth of the object's box into the crop (px)");
    v.field("band_px", p.bandPx, Range{1, 200}, "Half-width of the band around the warped boundary that is re-decided (px)");
    v.field("grabcut_iterations", p.grabCutIterations, Range{1, 10}, "GrabCut iterations per frame");
    v.field("smoothness", p.smoothness, Range{0.f, 1000.f}, "Contrast-sensitive smoothness of the band's graph cut");
    v.field("prior_weight", p.priorWeight, Range{0.f, 100.f}, "Weight of the warped mask against the colour models");
    v.field("box_grabcut", p.boxGrabCut, "Refine by GrabCut in the warped mask's box, seeded by its interior (else a band graph cut)");
    v.field("hybrid_reach_px", p.hybridReachPx, Range{0.f, 100.f}, "Add box GrabCut's result within this distance of the band cut to the output (0: off)");
    v.field("local_background", p.localBackground, "Learn the background colours from each frame's ring around the object too");
    v.field("drop_revealed", p.dropRevealed, "Clear the warped mask where the flow check fails (uncovered background)");
    v.field("grow_px", p.growPx, Range{0.f, 20.f}, "Growth of the warped mask before the refinement (px)");
    v.field("foreground_bias", p.foregroundBias, Range{-10.f, 10.f}, "Bias of the band's data term towards the object (nats)");
    v.field("colour_rate", p.colourRate, Range{0.f, 1.f}, "How fast the colour models follow the latest frames");
    v.field("colour_strips", p.colourStrips, Range{1, 32}, "Colour models per horizontal strip of the object's box (1: one model)");
    v.field("reach_px", p.reachPx, Range{0.f, 200.f}, "How far outside the warped mask the cut may add pixels (px; at least band_px)");
    v.field("prior_decay_px", p.priorDecayPx, Range{0.f, 500.f}, "Distance over which the prior fades outside the warped mask (px; 0: the band's blur only)");
    v.field("motion_weight", p.motionWeight, Range{0.f, 20.f}, "Weight of the evidence that a pixel moves unlike the background (0: off)");
    v.field("motion_floor_px", p.motionFloorPx, Range{0.1f, 50.f}, "Smallest residual against the background's motion that counts as moving (px)");
    v.field("motion_local_px", p.motionLocalPx, Range{0.f, 500.f}, "Reach of the local background motion (px; 0: one homography)");
    v.field("photo_weight", p.photoWeight, Range{0.f, 20.f}, "Weight of the evidence that the background's motion explains a pixel (0: off)");
    v.field("photo_tolerance", p.photoTolerance, Range{1.f, 255.f}, "Colour difference (sRGB codes) below which the background's motion explains a pixel");
    v.field("edge_spread_px", p.edgeSpreadPx, Range{0.f, 20.f}, "Growth of the stored masks over the object's edge (px; the propagation keeps the tight mask)");
    v.field("flow_boundary_px", p.flowBoundaryPx, Range{0.f, 64.f}, "Reach of the flow's motion-boundary refinement (px; 0: off)");
    v.field("flow_check_px", p.flowCheckPx, Range{0.1f, 100.f}, "Forward-backward error above which the flow is not trusted (px)");
    v.field("tracker", p.tracker, "Re-anchor with a bounding-box tracker (CSRT) when the flow drifts");
    v.field("drift_iou", p.driftIou, Range{0.f, 1.f}, "Overlap of mask and tracker boxes below which the mask is re-anchored");
    v.field("segmentation", p.segmentation, "GrabCut settings of the first frame");
}

/// Propagates one object's mask from frame to frame. start() takes the first frame and its mask;
/// each next() takes the following frame and returns its mask; correct() replaces the current
/// mask (a corrected mask is fed back to the following frames).
///
/// saveState() after a frame and restoreState() with that frame resume the propagation there
/// exactly: the next frames come out bit for bit as if it had never stopped (a correction on
/// frame k re-propagates from k without redoing the frames before).
class MaskPropagator {
public:
    virtual ~MaskPropagator() = default;
    virtual Status start(ConstImageView frame, ConstImageView mask) = 0;
    virtual Expected<Image> next(ConstImageView frame, Progress& progress) = 0;
    virtual void correct(ConstImageView mask) = 0;
    /// The state after the last frame, compressed with a checksum; empty when it cannot be kept
    /// (the re-anchoring tracker's state is OpenCV's own).
    virtual std::vector<std::uint8_t> saveState() const { return {}; }
    /// Resume after `frame`, the frame saveState() was called after. An error (a damaged or
    /// foreign state) leaves the propagator as it was.
    virtual Status restoreState(ConstImageView frame, const std::vector<std::uint8_t>& state) = 0;
    /// How many frames were re-anchored by the tracker so far (for tests and logs).
    virtual int reanchorCount() const { return 0; }
};

/// The classical propagator of the header comment.
std::unique_ptr<MaskPropagator> makeFlowPropagator(const PropagationParams& params);

/// The first frame's mask: GrabCut from the rectangle and scribbles (vision/segmentation.h).
Expected<Image> segmentFirstFrame(ConstImageView frame, const PixelRect& rect,
                                  const std::vector<vision::Scribble>& scribbles, const PropagationParams& params,
                                  Progress& progress);

/// The mask grown by `px` (a disc): what is stored and composited, so that an object moved or
/// delayed takes its mixed edge pixels along instead of leaving their outline behind.
Image spreadMask(ConstImageView mask, float px);

/// Frame (linear float/half, 3–4 channels) as 8-bit sRGB BGR for OpenCV's colour models.
cv::Mat srgbBgr8(ConstImageView linear);

/// The bounding box of the pixels > 127 of a U8 mask (empty rect when none).
PixelRect maskBounds(ConstImageView mask);

}  // namespace tl::retime
