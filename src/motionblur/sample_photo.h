#pragma once
// The demo's synthetic photo: a street under a sky with a red car (a body, a cabin, two black
// wheels and a white, clipped headlight) and a yellow ball in front of the car's rear, drawn
// analytically with 4 × 4 supersampling, in linear light (Float, 3 channels). The geometry is
// given in a 640 × 360 frame and scaled to the requested size.
#include "core/image/image.h"

namespace tl::motionblur {

Image renderSamplePhoto(int width = 640, int height = 360);

}  // namespace tl::motionblur
