#pragma once
// A synthetic retime scene with exact ground truth: two textured objects (A: a disc moving right,
// B: a square moving left) crossing over a textured background, optionally seen by a panning
// camera. Every frame can be rendered at any fractional object time, so the truths of retimes
// (A shifted, A at half speed with held frames or with true in-between states) are exact; the
// masks and the clean background plate come with it. Values are linear light, 3 channels float.
// Used by the demo and the tests.
#include <glm/vec2.hpp>

#include "core/image/image.h"

namespace tl::retime {

struct SampleSceneParams {
    int width = 320;
    int height = 180;
    int frames = 32;
    float panPxPerFrame = 0.0f;  // camera moves right: the world moves left in the image
};

/// Object positions in world coordinates at (fractional) object time t.
glm::vec2 sampleObjectA(const SampleSceneParams& p, double t);
glm::vec2 sampleObjectB(const SampleSceneParams& p, double t);
constexpr float kSampleDiscRadius = 26.0f;
constexpr float kSampleSquareHalf = 22.0f;

struct SampleFrame {
    Image colour;  // 3-channel float, linear
    Image maskA;   // U8 255 on A (visible pixels: A is in front of B)
    Image maskB;   // U8 255 on B where visible
};

/// Frame `t` of the camera, with object A at its own time tA and B at tB (tA = tB = t is the
/// original clip). `showA`/`showB` false leave the object out (the clean plate: both false).
SampleFrame renderSampleScene(const SampleSceneParams& p, double t, double tA, double tB, bool showA = true,
                              bool showB = true);

}  // namespace tl::retime
