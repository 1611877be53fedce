#pragma once
// A synthetic light-painting capture with known ground truth, for the demo, the tests and the
// benchmarks. An orthographic camera looks at a flat diffuse wall (z = 0) with a few coloured
// patches; a point light at height h in front of it (z = h) is carried left → right and back,
// waving up and down; a dark "person" (an ellipse in the plane z = h/2) follows it on the side
// it comes from, hides the wall behind him and casts shadows of the light; a thin pole in the
// foreground (in front of the light) hides the light for a frame or two on each pass; there is
// some ambient light. The light itself is a disc that saturates the sensor.
//
//   wall irradiance from the light at (lx, ly, h):  E(x, y) = I·h / d³,  d = |(lx, ly, h) − (x, y, 0)|,
//   zero where the segment to the light crosses the person's ellipse at z = h/2;
//   pixel = albedo · (ambient + E)  (linear), encoded V = L^(1/2.2) in 8 bits (plus, when
//   `noise` > 0, Gaussian noise of that σ in code values before rounding and clipping).
// The first ambientFrames frames have the light switched off.
#include <optional>
#include <string>

#include <glm/vec2.hpp>

#include "core/error.h"
#include "core/image/image.h"

namespace tl::lightpaint {

struct SampleCaptureParams {
    int width = 320, height = 180;
    int ambientFrames = 6;
    int passFrames = 60;           // frames per pass (two passes)
    float lightRadius = 4.5f;      // px, the visible disc
    float heightPx = 110.0f;       // the light's distance from the wall
    float peak = 0.45f;            // linear irradiance right under the light
    float ambient = 0.12f;
    float wavePeriod = 24.0f;      // frames per up-down wave
    bool person = true;
    bool pole = true;
    float gamma = 2.2f;
    float noise = 0.0f;            // sensor noise: Gaussian σ in 8-bit code values, before the clip
};

/// Frames in the capture: ambient + two passes.
int sampleFrameCount(const SampleCaptureParams& p);
/// The light's true position in frame f (nullopt while it is off).
std::optional<glm::vec2> sampleLightPosition(const SampleCaptureParams& p, int f);
/// Pass of frame f (0 right-moving, 1 back; −1 while off).
int samplePass(const SampleCaptureParams& p, int f);
/// The encoded 8-bit RGB frame f.
Image renderSampleCaptureFrame(const SampleCaptureParams& p, int f);
/// Ground truth, linear float RGB: the light's own contribution at position q (no person, no
/// pole shadow, no visible source) for one frame's exposure, times `scale`, added to `out`.
void addTrueLighting(const SampleCaptureParams& p, glm::vec2 q, float scale, ImageView out);
/// The true ambient image per frame (linear float RGB).
Image trueAmbient(const SampleCaptureParams& p);
/// The person's ellipse (centre, semi-axes) in frame f, or nullopt.
std::optional<std::pair<glm::vec2, glm::vec2>> samplePerson(const SampleCaptureParams& p, int f);
/// Write the capture as an FFV1 .mkv (lossless) or an image sequence pattern.
Status writeSampleCapture(const SampleCaptureParams& p, const std::string& path);

}  // namespace tl::lightpaint
