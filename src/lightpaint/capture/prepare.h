#pragma once
// Capture preparation (dissertation 2.3.1), `timelight lightpaint prepare VIDEO... -o DIR`:
// from each capture video (one per depth layer, 3D sculpting) to the lighting images of the
// bundle (bundle.h). Two streaming passes over each video; peak memory does not depend on its
// length (a few full frames, plus `guideFrames` 8-bit frames for the trimmed-mean guide):
//
//  pass 1 (camera values): light detection (detect.h) and tracking (track.h) on every frame,
//     the mean brightness of every frame, and the guide frames kept (8-bit, evenly spaced);
//     then the ambient frames (ambientFrames, or detected: the frames before the first
//     sighting of the light and before the brightness first rises by more than 2 %, less one
//     frame of margin), occlusions interpolated, the passes (before / after the turn, the
//     largest x of the track smoothed over ±15 frames) and the gamma fit (linearize.h);
//  pass 2 (linear): A = mean of the ambient frames; T = trimmed mean of the guide frames,
//     G = T − A; per tracked frame L = lin(frame) − A, the tracked light's region (grown)
//     filled from k·G (fill.h), optionally the specular highlights too, the person's side
//     measured (personSide), consecutive frames whose light moved less than mergePx merged
//     (averaged), and each kept image written as a .half file.
//
// The person's side: light only adds to the ambient A, and the person (dark, in front of the
// scene) hides it, so the frame is darker than A only where he stands; side = the side of the
// light's column with the larger mean darkening Σ max(0, mean(A) − mean(F)) per column; a weak
// or ambiguous one (less than 10 % between the two sides, or a mean below 1e-4: the person out
// of the frame) falls back to the pass (left → right: the person trails on the left).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/color/transfer.h"
#include "core/progress.h"
#include "lightpaint/capture/bundle.h"
#include "lightpaint/capture/detect.h"
#include "lightpaint/capture/fill.h"
#include "lightpaint/capture/track.h"

namespace tl::lightpaint {

struct PrepareParams {
    std::optional<int> ambientFrames;     // nullopt: detected
    std::optional<ColorSpace> colorSpace; // the camera's response tag; nullopt: by extension (movies Rec.709)
    LightDetectParams detect;
    TrackParams track;
    FillParams fill;
    float mergePx = 0.5f;                 // consecutive positions closer than this are merged
    int minLightFrames = 4;               // fewer tracked frames: "too short" error

    bool operator==(const PrepareParams&) const = default;
};

template <class V, FieldsOf<PrepareParams> Self>
void visitFields(V& v, Self& p) {
    v.field("ambient_frames", p.ambientFrames, Range{1, 1000000}, "Frames before the light (detected when absent)");
    v.field("color_space", p.colorSpace, "The capture's response tag, the gamma fit's input");
    v.field("detect", p.detect, "Light detection");
    v.field("track", p.track, "Light tracking");
    v.field("fill", p.fill, "Light-source removal");
    v.field("merge_px", p.mergePx, Range{0.0f, 100.0f}, "Merge consecutive positions closer than this (px)");
    v.field("min_light_frames", p.minLightFrames, Range{1, 100000}, "Fewest tracked frames a capture needs");
}

/// The cache key of a preparation: the videos' identities (mediaIdentity of each resolved file —
/// symbolic links and ".." resolved —: path, size, modification time) and the parameters.
std::string prepareKeyText(const std::vector<std::string>& videos, const PrepareParams& params);

/// Prepare the videos into `folder` (which must exist and be empty; the caller makes it appear
/// atomically). Errors: unreadable or corrupt video, too short, no light found, a video of
/// another size than the first, cancellation. `storage`: compressed lighting images (bundle
/// version 2) or raw halves (version 1).
Status prepareCapture(const std::vector<std::string>& videos, const PrepareParams& params,
                      const std::filesystem::path& folder, Progress& progress,
                      LightStorage storage = LightStorage::Compressed);

/// prepareCapture into a temporary folder beside `target`, then renamed to `target` (an existing
/// bundle there is replaced only on success).
Status exportCapture(const std::vector<std::string>& videos, const PrepareParams& params,
                     const std::filesystem::path& target, Progress& progress,
                     LightStorage storage = LightStorage::Compressed);

/// The ambient-frame rule on per-frame data (see the header comment): firstSeen is the first
/// frame with a tracked light (−1 for none), brightness the mean encoded value per frame.
/// Returns 0 when no frame qualifies.
int detectAmbientFrames(int firstSeen, const std::vector<double>& brightness);

/// Pass per frame from the track's x (frames without a light get −1): 0 up to the turn, 1 after.
std::vector<int> assignPasses(const std::vector<TrackSample>& track);

/// The person's side for a frame (see the header comment); lightX in px.
/// `guessed`, when given, says whether the two sides were too alike to tell (the pass decided).
Side personSide(ConstImageView linearFrame, ConstImageView ambient, float lightX, int pass, bool* guessed = nullptr);

}  // namespace tl::lightpaint
