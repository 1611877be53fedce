#pragma once
// The shared ground-truth capture of the light-painting tests: a synthetic capture
// (lightpaint/sample_capture.h) written as an FFV1 video and prepared once per test program.
#include <gtest/gtest.h>

#include <memory>

#include "lightpaint/capture/prepare.h"
#include "lightpaint/relight/relighter.h"
#include "lightpaint/render.h"
#include "lightpaint/sample_capture.h"
#include "support/test_support.h"

namespace tl::lightpaint::test {

struct GroundTruth {
    SampleCaptureParams params;
    std::unique_ptr<tl::test::ScratchDir> dir;
    std::string video, bundleDir;
    std::shared_ptr<CaptureBundle> bundle;
};

/// Made on first use: the capture video and its prepared bundle.
const GroundTruth& groundTruth();

/// Render samples with a bundle: exposure 1, ambient 1, no trail.
Image renderSamples(const std::shared_ptr<CaptureBundle>& b, const RelightParams& rp, std::span<const LightSample> s);

/// The truth: true ambient + Σ true lighting at the samples.
Image truthFor(const SampleCaptureParams& p, std::span<const LightSample> s);

/// A horizontal stroke of point lights (no trail).
std::vector<LightSample> lineSamples(glm::vec2 a, glm::vec2 b, float spacing, float intensity);

}  // namespace tl::lightpaint::test
