#pragma once
// A synthetic clip with known ground truth, for the demo and the tests: a bright disc moving
// along a circle over a textured, static background, rendered in linear light. Averaging the
// sub-frames of one frame interval is exact motion blur of the disc, so a mix of the clip can
// be checked against renderSampleFrame with subframes > 1.
#include "core/image/image.h"

namespace tl::mix {

struct SampleClipParams {
    int width = 320;
    int height = 180;
    int frames = 48;
    double discRadius = 14.0;  // pixels
    float discValue = 4.0f;    // linear; above 1, like a light source
};

/// Frame `frame` (may be fractional) as linear float RGB; `subframes` > 1 averages that many
/// evenly spaced instants over [frame, frame + 1).
Image renderSampleFrame(const SampleClipParams& p, double frame, int subframes = 1);

}  // namespace tl::mix
