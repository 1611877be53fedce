#pragma once
// Light-source detection (dissertation 2.3.1, "Light-source tracking"): the directly visible
// light saturates the sensor, so
//   1. seeds: pixels whose encoded value is ≥ threshold (1.0) on all channels;
//   2. growth: the seeds' connected regions (8-connected) of pixels ≥ grow (0.9) on all
//      channels (hysteresis thresholding);
//   3. a morphological closing (an ellipse of radius closeRadius) removes holes and noise;
//   4. connected regions of at least minArea pixels are the candidate lights.
// All on the camera's encoded values (0…1, integers normalized), before linearization, as the
// text's thresholds are camera values. Reflections of the light pass these tests too: the
// tracker (track.h) tells them apart.
#include <vector>

#include <glm/vec2.hpp>

#include "core/document/fields.h"
#include "core/geometry/raster.h"
#include "core/image/image.h"

namespace tl::lightpaint {

struct LightDetectParams {
    float threshold = 1.0f;  // seeds: every channel at least this (encoded)
    float grow = 0.9f;       // grown to every channel at least this
    int closeRadius = 2;     // px, closing element radius (0: none)
    int minArea = 3;         // px, smaller regions are noise

    bool operator==(const LightDetectParams&) const = default;
};

template <class V, FieldsOf<LightDetectParams> Self>
void visitFields(V& v, Self& p) {
    v.field("threshold", p.threshold, Range{0.0f, 1.0f}, "Saturation seed threshold (encoded)");
    v.field("grow", p.grow, Range{0.0f, 1.0f}, "Threshold the seeds grow to (encoded)");
    v.field("close_radius", p.closeRadius, Range{0, 32}, "Morphological closing radius (px)");
    v.field("min_area", p.minArea, Range{1, 100000}, "Smallest light region (px)");
}

struct LightRegion {
    glm::vec2 centre{0.0f};  // centroid, pixel coordinates (centre of pixel i is i + 0.5)
    float size = 0.0f;       // equivalent diameter 2·sqrt(area/π), px
    int area = 0;            // px
    PixelRect box;
    int label = 0;           // in Detection::labels
};

struct Detection {
    Image labels;  // 1 channel Float: region label (1…n) as float, 0 elsewhere
    std::vector<LightRegion> regions;
};

/// Detect the saturated lights of an encoded RGB float frame (encodedRgb()).
Detection detectLights(ConstImageView encodedRgb, const LightDetectParams& params);

/// Pixels at least `threshold` on every channel, but not in `exclude` (> 0.5): specular
/// highlights once the light itself is masked (2.3.1 "Specularities"). 1-channel Float mask.
Image saturatedMask(ConstImageView encodedRgb, float threshold, ConstImageView exclude);

}  // namespace tl::lightpaint
