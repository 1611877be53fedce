#pragma once
// Tracking the light over time (dissertation 2.3.1). The text initializes on the regions of the
// thresholded image, triggers when the light enters from the left, matches each frame to the
// next by the sum of squared differences over translations, and accepts a match only for a
// small size change (Δs < 20 %) and a small movement (Δd < 5 % of the size s).
//
// The 5 % s movement bound cannot hold for a light waved at 30 fps (it moves 10 px and more per
// frame, a few percent of its size only at standstill), so timelight bounds the *deviation from
// a constant-velocity prediction* instead, and the search follows the velocity:
//   predicted   q = p_{t−1} + v_{t−1}·(frames since the last sighting)
//   search      a window of radius R = max(minSearchPx, maxDeviation·s)·√k + |v| around q (k the
//               frames since the last sighting); while the velocity is not known yet (the
//               track's second frame) R = max(R, maxSpeedPx): a light entering at up to
//               maxSpeedPx (48) px per frame is caught, and from then on the radius follows it;
//               the previous frame's patch (2·s + 8 px square, encoded grey) matched over every
//               translation in it by SSD (cv::matchTemplate TM_SQDIFF);
//   accept      the detected region nearest the SSD match, if its size changed < maxSizeChange
//               (20 %) and it lies within maxDeviation·s + minSearchPx of q;
//   position    that region's centroid (sub-pixel).
// So a light at 10 px/frame (or 40) is followed as long as it changes speed by less than about
// one light size per frame. A reflection elsewhere is never matched (outside the window, or a
// worse SSD/size). Failing that, a region of the light's size (< 20 % change) within maxSpeedPx
// per frame of the last sighting re-acquires the track with its velocity reset (the turn between
// the passes, a sudden swing). A frame with no acceptable region is an occlusion: the track coasts on its
// prediction for up to maxOcclusionFrames frames, and those frames' positions are interpolated
// between the sightings around them (fillOcclusions). A longer loss ends the track; it restarts
// on the largest region. Velocity is smoothed: v = (v + Δp)/2.
#include <optional>
#include <vector>

#include "core/document/fields.h"
#include "lightpaint/capture/detect.h"

namespace tl::lightpaint {

struct TrackParams {
    float maxSizeChange = 0.2f;    // relative (text: 20 %)
    float maxDeviation = 1.0f;     // in light sizes, from the constant-velocity prediction
    float minSearchPx = 12.0f;     // px, the smallest search radius
    float maxSpeedPx = 48.0f;      // px per frame, the search radius before the velocity is known
    int maxOcclusionFrames = 12;   // frames a track coasts without a sighting
    bool enterFromLeft = true;     // start on the region nearest the left edge (the text's trigger)

    bool operator==(const TrackParams&) const = default;
};

template <class V, FieldsOf<TrackParams> Self>
void visitFields(V& v, Self& p) {
    v.field("max_size_change", p.maxSizeChange, Range{0.01f, 1.0f}, "Largest relative size change per frame");
    v.field("max_deviation", p.maxDeviation, Range{0.1f, 10.0f}, "Largest deviation from the prediction (light sizes)");
    v.field("min_search_px", p.minSearchPx, Range{1.0f, 500.0f}, "Smallest search radius (px)");
    v.field("max_speed_px", p.maxSpeedPx, Range{1.0f, 1000.0f}, "Search radius before the velocity is known (px)");
    v.field("max_occlusion_frames", p.maxOcclusionFrames, Range{0, 1000}, "Frames the track survives unseen");
    v.field("enter_from_left", p.enterFromLeft, "Start on the region nearest the left edge");
}

enum class TrackState { None, Seen, Occluded };

struct TrackSample {
    TrackState state = TrackState::None;
    glm::vec2 position{0.0f};
    float size = 0.0f;
    int regionLabel = 0;  // the region in that frame's detection (Seen only)
};

/// Streaming tracker: feed frames in order, keeping only the previous frame's grey image.
class LightTracker {
public:
    explicit LightTracker(TrackParams params = {}) : m_p(params) {}
    /// encodedRgb: the frame (encodedRgb()); det: its detection. Returns this frame's sample.
    TrackSample feed(ConstImageView encodedRgb, const Detection& det);

private:
    TrackParams m_p;
    cv::Mat m_prevGrey;
    bool m_active = false;
    glm::vec2 m_pos{0.0f}, m_vel{0.0f};
    float m_size = 0.0f;
    int m_unseen = 0;
    int m_age = 0;  // sightings in this track
};

/// Occluded samples between two sightings get positions and sizes interpolated linearly
/// between them; occluded samples at the end of a track (never seen again) become None.
void fillOcclusions(std::vector<TrackSample>& track);

}  // namespace tl::lightpaint
