#pragma once
// Depth layers and objects of a photo (dissertation 3.3.1, "Object Selection").
//
// Layers. Layer 1 is the foreground of the vision layer's coarse-to-fine GrabCut
// (vision/segmentation.h) from the rectangle, with every layer-k scribble (k ≥ 1) as foreground
// and background scribbles as background. Overlapping objects are separated recursively, as the
// text says: layer k + 1 is GrabCut run again on the previous foreground only — its rectangle is
// the bounding box of layer k, its foreground scribbles those labelled k + 1 or higher, its
// background scribbles those labelled k or lower, and its result is intersected with layer k.
// Layer k + 1 is run only when some scribble is labelled k + 1 or higher. An imported mask
// defines its layer instead (values > 0.5), without segmentation. A pixel's label is the
// highest layer containing it (0: background), so a higher layer is nearer.
//
// Two rules the text leaves open. (1) In the recursion (k ≥ 2) a component of the new layer that
// no layer-k-or-higher scribble touches goes back to layer k − 1: GrabCut inside the previous
// foreground has only the user's scribbles to tell the layers apart, and a region no scribble
// claims (a car's roof next to a ball marked as layer 2) belongs with the layer it was found in.
// (2) A segmented layer is grown by `edgeGrowPx` (default 1) into the layers behind it, so the
// anti-aliased edge pixels, which mix the object's colour into the background's, move with the
// object instead of staying behind as a thin outline. Imported masks are used as they are.
//
// Objects. Each layer's pixels split into 8-connected components (cv::connectedComponents);
// objects of the document pick components by a point (or take a whole layer). Components
// smaller than `minObjectPx` are not objects of their own: they join the object whose picked
// component's box (grown by 8 px) holds their centre, else they stay put.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "core/error.h"
#include "core/geometry/raster.h"
#include "core/image/image.h"
#include "core/progress.h"
#include "vision/segmentation.h"

namespace tl::motionblur {

struct LayerScribble {
    int label = 1;                      // 0 background, 1–4 layer
    std::vector<glm::vec2> points;
    float widthPx = 8.0f;
};

struct LayerInput {
    ConstImageView photo;               // encoded (U8/U16) or linear (Half/Float), 3–4 channels
    std::optional<PixelRect> rect;
    std::vector<LayerScribble> scribbles;
    std::array<Image, 4> importedMasks; // per layer 1–4; empty: segment that layer
    vision::SegmentationParams params;
    int edgeGrowPx = 1;
};

/// U8 label image, the photo's size: 0 background, k the highest layer holding the pixel.
/// Errors name the layer (e.g. GrabCut found nothing left as background for layer 2).
Expected<Image> segmentLayers(const LayerInput& in, Progress& progress);

/// The studio's session on one photo: segmentLayers, then scribbles added one at a time. Layer 1
/// keeps its vision::InteractiveSegmentation session, so a scribble re-runs it incrementally
/// (from its models, a few iterations); the deeper layers, whose rectangles follow layer 1's
/// result, are segmented again. labels() always equals segmentLayers of the scribbles so far
/// up to GrabCut's dependence on its starting point. Move-only.
class LayeredSegmentation {
public:
    static Expected<LayeredSegmentation> start(const LayerInput& in, Progress& progress);
    /// Adds a scribble (label 0–4) and updates the labels. A scribble layer 1 refuses (or a
    /// cancel during it) leaves the session as it was; when a deeper layer then fails, the
    /// scribble is kept, the labels stay the previous ones and the error is returned.
    Status addScribble(const LayerScribble& s, Progress& progress);
    const Image& labels() const { return m_labels; }
    /// Coarse GrabCut iterations the last update of layer 1 ran (incremental: at most
    /// params.incrementalIterations).
    int lastLayer1Iterations() const { return m_layer1Iterations; }

private:
    LayeredSegmentation() = default;
    Status update(Progress& progress);
    Image m_photo;
    LayerInput m_in;  // photo views m_photo
    std::optional<vision::InteractiveSegmentation> m_layer1;
    Image m_labels;
    int m_layer1Iterations = 0;
};

struct Component {
    int layer = 0;
    int area = 0;
    PixelRect bounds;
    glm::vec2 centre{0.0f};
};

/// 8-connected components of each layer 1–4 of a label image: ids (CV_32S, −1 on background,
/// else the index into `components`).
struct Components {
    cv::Mat ids;
    std::vector<Component> list;
};
Components layerComponents(ConstImageView labels);

/// The component of `layer` holding point p, else the nearest one within `searchPx`; −1 if none.
int componentAt(const Components& c, int layer, glm::vec2 p, int searchPx = 12);

}  // namespace tl::motionblur
