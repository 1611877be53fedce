#pragma once
// What the studio shows of a capture under the painting: where the light was in every kept
// frame, which side the person was on, and the region the captured positions cover — their
// convex hull, inside which the relighting interpolates between captured images; outside it
// the light is extrapolated from the hull's edge (relight/weights.h), so a stroke there is a guess.
#include <memory>
#include <optional>
#include <vector>

#include <glm/vec2.hpp>

#include "core/document/document.h"
#include "lightpaint/capture/bundle.h"
#include "lightpaint/document.h"

namespace tl::lightpaint {

struct CaptureCoverage {
    std::vector<glm::vec2> positions;  // every kept light
    std::vector<Side> person;          // the person's side at each
    std::vector<glm::vec2> hull;       // the covered region's corners in order; empty: under 3 lights
    bool inside(glm::vec2 p) const;    // in the covered region (or on its edge)
};

CaptureCoverage captureCoverage(const CaptureBundle& bundle);

/// The runs of a stroke's path (its polyline, or its spline as the render flattens it) that lie
/// outside the covered region, checked every 2 px: where its light is extrapolated.
std::vector<std::vector<glm::vec2>> runsOutside(const CaptureCoverage& coverage, const Stroke& stroke);

/// The capture a document paints with when it is ready — its exported bundle, or its preparation
/// in the project's cache — without preparing anything; nullopt when it is not prepared yet.
std::optional<std::shared_ptr<CaptureBundle>> preparedCapture(const LoadedDocument& doc);

}  // namespace tl::lightpaint
