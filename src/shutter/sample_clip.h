#pragma once
// The shutter demo's synthetic high-frame-rate clip: objects moving at different speeds over a
// textured static background, in linear light, fully exposed (each frame averages sub-frames over
// its whole interval, as a 360° high-speed capture would). A fast disc crosses the top half, a
// slow square the bottom half, and a medium bar moves down the right side.
#include "core/image/image.h"

namespace tl::shutter {

struct ShutterClipParams {
    int width = 320;
    int height = 180;
    int frames = 96;       // at 240 fps: 0.4 s
    int subframes = 4;     // per frame: the full exposure
};

/// Frame `frame` as linear float RGB.
Image renderShutterClipFrame(const ShutterClipParams& p, int frame);

}  // namespace tl::shutter
