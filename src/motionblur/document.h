#pragma once
// The motion blur document (mode "motionblur", dissertation chapter 3): one photo and everything
// the user made on it — the segmentation input (a rectangle, scribbles labelled background or
// depth layer 1–4, imported masks per layer), the objects picked out of the resulting layers
// with their back-to-front order, a motion per object and for the background (none, a vector, a
// polyline/curve path, or a multi-directional field of annotation segments), per-object effects
// (Harris shutter, motion trail), the camera mode, HDR regions and a mirror axis. Nothing derived
// (masks, components, diffused fields) is stored.
//
// Coordinates are image pixels of the photo (x right, y down, pixel (i, j) covers
// [i, i+1) × [j, j+1)); points are [x, y] lists. Objects are connected components of one depth
// layer: an object names its layer and, optionally, a point `at` inside the component it means
// (without `at`, every component of the layer that no other object names). Components that no
// object names stay static but still occlude. Layer k+1 is segmented inside layer k's
// foreground, so a higher layer is nearer; `order` (object ids, back to front) overrides that.
#include <optional>
#include <string>
#include <vector>

#include "core/document/document.h"
#include "motionblur/kernels.h"
#include "solvers/diffusion.h"
#include "vision/segmentation.h"

namespace tl::motionblur {

constexpr int kMaxLayers = 4;
constexpr float kCoordLimit = 1e6f;

enum class MotionType { None, Vector, Path, Field };
enum class Integration { Straight, Streamline };

/// One annotation of a multi-directional motion (3.3.3): the drawn segment gives the direction
/// θ and length l; it constrains the pixels under it (a stroke `width_px` wide) or, when `brush`
/// has points, the brushed area (a stroke through them `brush_width_px` wide).
struct FieldSegment {
    std::vector<float> from;                    // [x, y]
    std::vector<float> to;                      // [x, y]
    float widthPx = 3.0f;
    std::vector<std::vector<float>> brush;      // [[x, y], ...]; empty: the pixels under the segment
    float brushWidthPx = 24.0f;
    bool operator==(const FieldSegment&) const = default;
};

template <class V, FieldsOf<FieldSegment> Self>
void visitFields(V& v, Self& s) {
    v.field("from", s.from, Range{-kCoordLimit, kCoordLimit}, "Start of the drawn segment [x, y] (px)");
    v.field("to", s.to, Range{-kCoordLimit, kCoordLimit}, "End of the drawn segment [x, y] (px)");
    v.field("width_px", s.widthPx, Range{1.f, 256.f}, "Width of the constrained band under the segment (px)");
    v.field("brush", s.brush, Range{-kCoordLimit, kCoordLimit}, "Brushed area the segment is bound to");
    v.field("brush_width_px", s.brushWidthPx, Range{1.f, 1024.f}, "Brush width (px)");
}

/// How an object (or the background) moved during the virtual exposure.
struct Motion {
    MotionType type = MotionType::None;
    std::vector<float> vector;                  // [dx, dy] px, type "vector"
    std::vector<std::vector<float>> path;       // [[x, y], ...] image points, type "path"
    bool curve = false;                         // path through a Catmull-Rom curve of its points
    Anchor anchor = Anchor::Middle;             // where in the exposure the photo shows the object
    std::vector<FieldSegment> segments;         // type "field"
    Integration integration = Integration::Streamline;  // type "field"
    bool operator==(const Motion&) const = default;
};

template <class V, FieldsOf<Motion> Self>
void visitFields(V& v, Self& m) {
    v.choice("type", m.type,
             {{"none", MotionType::None}, {"vector", MotionType::Vector}, {"path", MotionType::Path},
              {"field", MotionType::Field}},
             "Kind of motion");
    v.field("vector", m.vector, Range{-4096.f, 4096.f}, "Displacement over the exposure [dx, dy] (px)");
    v.field("path", m.path, Range{-kCoordLimit, kCoordLimit}, "Motion path through image points");
    v.field("curve", m.curve, "Smooth the path with a Catmull-Rom curve");
    v.choice("anchor", m.anchor, {{"start", Anchor::Start}, {"middle", Anchor::Middle}, {"end", Anchor::End}},
             "Where in the exposure the photo shows the object");
    v.field("segments", m.segments, "Annotation segments of a multi-directional motion");
    v.choice("integration", m.integration,
             {{"straight", Integration::Straight}, {"streamline", Integration::Streamline}},
             "Walk along the direction fixed at the pixel, or re-read it at every step");
}

struct ObjectSpec {
    std::string id;                             // stable, unique: "car", "ball"
    int layer = 1;                              // depth layer 1–4
    std::vector<float> at;                      // [x, y] inside the component; empty: the whole layer
    Motion motion;
    bool harris = false;                        // Harris shutter (3.4.2)
    bool trail = false;                         // motion trail (3.4.3): the sharp object over its blur
    float trailOpacity = 1.0f;
    std::string mirrorOf;                       // this object is the reflection of that one
    bool operator==(const ObjectSpec&) const = default;
};

template <class V, FieldsOf<ObjectSpec> Self>
void visitFields(V& v, Self& o) {
    v.required("id", o.id, "Stable object id");
    v.field("layer", o.layer, Range{1, kMaxLayers}, "Depth layer (1 farthest … 4 nearest)");
    v.field("at", o.at, Range{-kCoordLimit, kCoordLimit}, "A point inside the component [x, y] (px)");
    v.field("motion", o.motion, "The object's motion");
    v.field("harris", o.harris, "Harris shutter: red and blue follow half the motion each way");
    v.field("trail", o.trail, "Motion trail: the sharp object over its own blur");
    v.field("trail_opacity", o.trailOpacity, Range{0.f, 1.f}, "Opacity of the sharp object of a trail");
    v.field("mirror_of", o.mirrorOf, "Id of the object this one reflects (uses the mirror axis)");
}

struct BackgroundSpec {
    Motion motion;
    bool harris = false;
    bool operator==(const BackgroundSpec&) const = default;
};

template <class V, FieldsOf<BackgroundSpec> Self>
void visitFields(V& v, Self& b) {
    v.field("motion", b.motion, "The background's motion");
    v.field("harris", b.harris, "Harris shutter on the background");
}

/// Label of a segmentation scribble: 0 background, 1–4 a depth layer.
struct LabelledScribble {
    int label = 1;
    std::vector<std::vector<float>> points;
    float widthPx = 8.0f;
    bool operator==(const LabelledScribble&) const = default;
};

template <class V, FieldsOf<LabelledScribble> Self>
void visitFields(V& v, Self& s) {
    v.choice("label", s.label,
             {{"background", 0}, {"layer1", 1}, {"layer2", 2}, {"layer3", 3}, {"layer4", 4}},
             "What the scribbled pixels are");
    v.field("points", s.points, Range{-kCoordLimit, kCoordLimit}, "Stroke points [[x, y], ...] (px)");
    v.field("width_px", s.widthPx, Range{0.5f, 512.f}, "Stroke width (px)");
}

/// A mask file that defines one layer instead of segmenting it (> 0.5 is inside).
struct MaskImport {
    int layer = 1;
    MediaRef mask;
    bool operator==(const MaskImport&) const = default;
};

template <class V, FieldsOf<MaskImport> Self>
void visitFields(V& v, Self& m) {
    v.field("layer", m.layer, Range{1, kMaxLayers}, "Depth layer the mask defines");
    v.required("mask", m.mask, "Mask image, the photo's size");
}

struct HdrRegion {
    std::vector<float> rect;                    // [x0, y0, x1, y1] px
    float threshold = 0.98f;                    // t
    float exponent = 2.0f;                      // T
    bool operator==(const HdrRegion&) const = default;
};

template <class V, FieldsOf<HdrRegion> Self>
void visitFields(V& v, Self& h) {
    v.field("rect", h.rect, Range{-kCoordLimit, kCoordLimit}, "Region [x0, y0, x1, y1] (px)");
    v.field("threshold", h.threshold, Range{0.5f, 0.999f}, "t: encoded values above it are expanded");
    v.field("exponent", h.exponent, Range{1.f, 8.f}, "T: the expansion's power");
}

struct MirrorAxis {
    std::vector<float> from;                    // [x, y]
    std::vector<float> to;                      // [x, y]
    bool operator==(const MirrorAxis&) const = default;
};

template <class V, FieldsOf<MirrorAxis> Self>
void visitFields(V& v, Self& m) {
    v.field("from", m.from, Range{-kCoordLimit, kCoordLimit}, "A point of the axis [x, y]");
    v.field("to", m.to, Range{-kCoordLimit, kCoordLimit}, "Another point of the axis [x, y]");
}

enum class CameraMode { Static, Panning };

/// The solvers' parameters compare field by field (they declare no comparison of their own).
inline bool operator==(const solvers::DiffusionParams& a, const solvers::DiffusionParams& b) {
    return a.jacobiSmall == b.jacobiSmall && a.jacobiLarge == b.jacobiLarge && a.smallLevelSize == b.smallLevelSize &&
           a.converged == b.converged && a.tolerance == b.tolerance && a.maxCycles == b.maxCycles;
}

/// How the background an object reveals is filled (composite.h, step 2).
enum class RevealedFill {
    Patch,   // exemplar inpainting from the layer's own pixels: texture and structure continue
    Mirror,  // the text's mirror ("ping-pong") along the motion
};

struct MotionBlurDocument {
    MediaRef photo;
    std::vector<float> rect;                    // [x0, y0, x1, y1]; empty: no rectangle
    std::vector<LabelledScribble> scribbles;
    std::vector<MaskImport> masks;
    vision::SegmentationParams segmentation;
    int minObjectPx = 16;                       // smaller components are not objects (stay put)
    int edgeGrowPx = 1;                         // segmented layers grow this much into what lies behind
    std::vector<ObjectSpec> objects;
    std::vector<std::string> order;             // ids back to front; empty: by layer
    BackgroundSpec background;
    CameraMode camera = CameraMode::Static;
    std::string follow;                         // panning: the followed object (default: the first moving one)
    std::vector<HdrRegion> hdr;
    std::optional<MirrorAxis> mirror;
    PsfParams psf;
    solvers::DiffusionParams diffusion;
    RevealedFill revealedFill = RevealedFill::Patch;
    bool operator==(const MotionBlurDocument&) const = default;
};

template <class V, FieldsOf<MotionBlurDocument> Self>
void visitFields(V& v, Self& d) {
    v.required("photo", d.photo, "The photo");
    v.field("rect", d.rect, Range{-kCoordLimit, kCoordLimit}, "Segmentation rectangle [x0, y0, x1, y1] (px)");
    v.field("scribbles", d.scribbles, "Segmentation scribbles");
    v.field("masks", d.masks, "Imported layer masks");
    v.field("segmentation", d.segmentation, "GrabCut settings");
    v.field("min_object_px", d.minObjectPx, Range{1, 1 << 30}, "Smallest component that is an object (px)");
    v.field("edge_grow_px", d.edgeGrowPx, Range{0, 8}, "Grow segmented layers over their anti-aliased edge (px)");
    v.field("objects", d.objects, "Objects with their motions and effects");
    v.field("order", d.order, "Object ids back to front");
    v.field("background", d.background, "The background's motion");
    v.choice("camera", d.camera, {{"static", CameraMode::Static}, {"panning", CameraMode::Panning}},
             "Static camera, or a camera panning with the followed object");
    v.field("follow", d.follow, "Panning: id of the object the camera follows");
    v.field("hdr", d.hdr, "HDR hallucination regions");
    v.field("mirror", d.mirror, "Mirror axis for reflections");
    v.field("psf", d.psf, "Motion kernel settings");
    v.field("diffusion", d.diffusion, "Diffusion of multi-directional annotations");
    v.choice("revealed_fill", d.revealedFill, {{"patch", RevealedFill::Patch}, {"mirror", RevealedFill::Mirror}},
             "How the background a moving object reveals is filled: patches of what is around it, or the mirror along the motion");
}

/// Read and validate a motion blur document: points have two values, rectangles four, object
/// ids are unique, `order`, `follow` and `mirror_of` name objects, a vector motion has a vector,
/// a path two points or more, a field one segment or more, mirror_of needs a mirror axis, and
/// something defines the layers (a rectangle or masks) when objects exist.
Expected<MotionBlurDocument> readMotionBlurDocument(const LoadedDocument& doc);

/// Every coordinate of the document against the photo it annotates (width × height): points and
/// rectangle corners lie within the photo and a margin of one photo size on each side (x from −w
/// to 2w, y from −h to 2h: an object may move in from outside the frame), motion vectors are at
/// most 3w × 3h (what two such points can span). The work of a blur grows with its length, so
/// a stray point (y = 468118 on a 1000-pixel photo) is refused here, naming it, rather than
/// rendering for hours.
Status checkCoordinatesInPhoto(const MotionBlurDocument& d, int width, int height, const JsonLocation& root);

/// Points of a [[x, y], ...] list.
std::vector<glm::vec2> toPoints(const std::vector<std::vector<float>>& list);
inline glm::vec2 toPoint(const std::vector<float>& p) { return {p[0], p[1]}; }

}  // namespace tl::motionblur
