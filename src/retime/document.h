#pragma once
// The retime document (mode "retime", dissertation chapter 5): a clip, the objects selected in
// it (a rectangle and scribbles on the frame where each appears, corrections, or masks from
// elsewhere), what the user did to each object's timing and position, the compositing order, and
// the reconstruction tools that fill what the edits reveal. Everything an editor edits is here;
// nothing derived (propagated masks live in the project's cache, masks/mask_store.h).
//
// Coordinates are pixels of the clip (pixel (i, j) covers [i, i+1) × [j, j+1)); times are frame
// numbers of the clip (input) or of the output (output frame t shows the background of input
// frame t: the output has the clip's length).
#include <optional>
#include <string>
#include <vector>

#include "core/document/document.h"
#include "retime/masks/propagator.h"
#include "retime/timemap.h"
#include "solvers/poisson.h"
#include "vision/background_motion.h"
#include "vision/interpolate.h"

namespace tl::retime {

using Points = std::vector<std::vector<float>>;  // [[x, y], ...]

/// A brush stroke: the scribbles of the first frame, and mask corrections on any frame.
struct Stroke {
    Points points;
    float width = 8.0f;
    bool erase = false;   // scribbles: background; corrections: remove from the mask
    bool operator==(const Stroke&) const = default;
};
template <class V, FieldsOf<Stroke> Self>
void visitFields(V& v, Self& s) {
    v.required("points", s.points, Range{-1e5f, 1e5f}, "Polyline [[x, y], ...] in px");
    v.field("width", s.width, Range{0.5f, 1000.f}, "Brush width (px)");
    v.field("erase", s.erase, "Background scribble / remove from the mask");
}

/// A brush correction of one frame's mask.
struct Correction {
    int frame = 0;
    Stroke stroke;
    bool feedBack = true;  // the corrected mask is propagated to the following frames
    bool operator==(const Correction&) const = default;
};
template <class V, FieldsOf<Correction> Self>
void visitFields(V& v, Self& c) {
    v.required("frame", c.frame, Range{0, 100000000}, "Input frame the stroke corrects");
    v.required("stroke", c.stroke, "The brush stroke");
    v.field("feed_back", c.feedBack, "Propagate the corrected mask to the following frames");
}

struct LassoKey {
    int frame = 0;
    Points points;
    bool operator==(const LassoKey&) const = default;
};
template <class V, FieldsOf<LassoKey> Self>
void visitFields(V& v, Self& k) {
    v.required("frame", k.frame, Range{0, 100000000}, "Input frame of this key");
    v.required("points", k.points, Range{-1e5f, 1e5f}, "Polygon [[x, y], ...] (px); every key has the same point count");
}

/// A keyframed lasso: between its first and last key the polygon is interpolated point by point
/// (linearly) and added to (or removed from) the mask of every frame.
struct Lasso {
    std::vector<LassoKey> keys;
    bool erase = false;
    bool feedBack = true;
    bool operator==(const Lasso&) const = default;
};
template <class V, FieldsOf<Lasso> Self>
void visitFields(V& v, Self& l) {
    v.required("keys", l.keys, "Keyframes, frames increasing");
    v.field("erase", l.erase, "Remove the lasso's inside from the mask (else add it)");
    v.field("feed_back", l.feedBack, "Propagate the corrected masks to the following frames");
}

struct ShiftKey {
    double t = 0.0;
    float x = 0.0f, y = 0.0f;
    bool operator==(const ShiftKey&) const = default;
};
template <class V, FieldsOf<ShiftKey> Self>
void visitFields(V& v, Self& k) {
    v.required("t", k.t, Range{-1e9, 1e9}, "Output frame");
    v.field("x", k.x, Range{-1e5f, 1e5f}, "Horizontal shift (px, right positive)");
    v.field("y", k.y, Range{-1e5f, 1e5f}, "Vertical shift (px, down positive)");
}

enum class Sampling { Nearest, Interpolated };

/// An optional per-object shutter (5.3.4): the object's frames (colour premultiplied by its mask,
/// and the mask) are summed with these weights over a window centred on τ by the shutter engine
/// (temporal/shutter_function.h shutterSum, normalized), then alpha-blended in compositing order.
/// natural_blur samples the window at τ + ρ·(j − Τ/2) (ρ the object's current speed; |ρ| > 1 adds
/// ⌈|ρ|⌉ samples per weight so the sum covers the path), so a sped-up object gets the blur of its
/// new speed; with no weights, natural_blur uses a one-frame box.
struct ObjectShutter {
    std::vector<float> weights;  // empty: no shutter
    bool naturalBlur = false;    // scale the window by the object's speed ρ (motion blur its new speed implies)
    bool operator==(const ObjectShutter&) const = default;
};
template <class V, FieldsOf<ObjectShutter> Self>
void visitFields(V& v, Self& s) {
    v.field("weights", s.weights, Range{0.f, 1.f}, "Shutter weights s(tau) over input frames centred on tau (empty: none)");
    v.field("natural_blur", s.naturalBlur, "Scale the shutter window by the object's speed");
}

struct RetimeObject {
    std::string id;              // stable id, "obj1"
    std::string name;
    // Selection (ignored when `masks` or `source` is given).
    int startFrame = 0;          // input frame where the object appears; masks before it are empty
    std::optional<int> endFrame; // last input frame with the object (default: the clip's last)
    std::vector<int> rect;       // [x, y, w, h] on startFrame
    std::vector<Stroke> scribbles;
    std::vector<Correction> corrections;
    std::vector<Lasso> lassos;
    std::optional<MediaRef> masks;  // masks made elsewhere (a sequence of 8-bit masks), not propagated
    std::string source;          // a duplicate: the id of the object whose masks it uses
    // Edits.
    std::vector<TimeKey> timeMap;
    Sampling sampling = Sampling::Nearest;
    std::vector<ShiftKey> shift;
    bool removed = false;        // A_o := 0
    ObjectShutter shutter;
    bool operator==(const RetimeObject&) const = default;
};
template <class V, FieldsOf<RetimeObject> Self>
void visitFields(V& v, Self& o) {
    v.required("id", o.id, "Stable id");
    v.field("name", o.name, "Display name");
    v.field("start_frame", o.startFrame, Range{0, 100000000}, "Input frame where the object appears");
    v.field("end_frame", o.endFrame, Range{0, 100000000}, "Last input frame with the object");
    v.field("rect", o.rect, Range{-100000, 100000}, "Selection rectangle [x, y, w, h] on start_frame");
    v.field("scribbles", o.scribbles, "Scribbles on start_frame (erase: background)");
    v.field("corrections", o.corrections, "Brush corrections of single frames");
    v.field("lassos", o.lassos, "Keyframed lasso corrections");
    v.field("masks", o.masks, "Masks made elsewhere, instead of propagation");
    v.field("source", o.source, "Duplicate of this object id (uses its masks)");
    v.field("time_map", o.timeMap, "Keyframes of the time map tau(t)");
    v.choice("sampling", o.sampling, {{"nearest", Sampling::Nearest}, {"interpolated", Sampling::Interpolated}},
             "Fractional tau: nearest frame or flow-interpolated in-between");
    v.field("shift", o.shift, "Keyframed spatial shift (linear between keys)");
    v.field("removed", o.removed, "Remove the object from the output");
    v.field("shutter", o.shutter, "Per-object shutter");
}

enum class FillKind { Temporal, Patch, Anchors };
enum class ValidPixels { Background, Object };
enum class Propagation { AsIs, Flow, Lasso };

struct Anchor {
    std::vector<float> dst;  // [x, y] in the filled frame
    std::vector<float> src;  // [x, y] in the source frame
    int srcFrame = 0;
    bool operator==(const Anchor&) const = default;
};
template <class V, FieldsOf<Anchor> Self>
void visitFields(V& v, Self& a) {
    v.required("dst", a.dst, Range{-1e5f, 1e5f}, "Destination [x, y] (px) in the annotated frame");
    v.required("src", a.src, Range{-1e5f, 1e5f}, "Source [x, y] (px)");
    v.required("src_frame", a.srcFrame, Range{0, 100000000}, "Source input frame");
}

/// A reconstruction tool (5.3.3) annotated on `frame` and applied to frames [frame, last].
struct Fill {
    FillKind kind = FillKind::Temporal;
    int frame = 0;
    std::optional<int> last;          // default: the annotated frame only
    Points region;                    // lasso of the area to fill (empty: every mismatch)
    std::vector<LassoKey> regionKeys; // keyframed region (propagation "lasso")
    // patch
    int srcFrame = 0;
    std::vector<float> offset;        // [dx, dy]: the patch copies pixel p + offset of srcFrame
    // anchors
    std::vector<Anchor> anchors;
    ValidPixels valid = ValidPixels::Background;
    std::string validObject;          // for valid "object"
    Propagation propagate = Propagation::AsIs;
    int maxDistance = 60;             // temporal: farthest frame searched
    bool operator==(const Fill&) const = default;
};
template <class V, FieldsOf<Fill> Self>
void visitFields(V& v, Self& f) {
    v.choice("kind", f.kind, {{"temporal", FillKind::Temporal}, {"patch", FillKind::Patch}, {"anchors", FillKind::Anchors}},
             "Reconstruction tool");
    v.field("frame", f.frame, Range{0, 100000000}, "Output frame the tool is annotated on");
    v.field("last", f.last, Range{0, 100000000}, "Last output frame it is propagated to");
    v.field("region", f.region, Range{-1e5f, 1e5f}, "Lasso of the area to fill (empty: every mismatch)");
    v.field("region_keys", f.regionKeys, "Keyframed region for propagation \"lasso\"");
    v.field("src_frame", f.srcFrame, Range{0, 100000000}, "Patch: source input frame");
    v.field("offset", f.offset, Range{-1e5f, 1e5f}, "Patch: source offset [dx, dy] (px)");
    v.field("anchors", f.anchors, "Anchor points");
    v.choice("valid", f.valid, {{"background", ValidPixels::Background}, {"object", ValidPixels::Object}},
             "Pixels a tool may copy: background only, or one object's");
    v.field("valid_object", f.validObject, "Object id for valid \"object\"");
    v.choice("propagate", f.propagate, {{"as_is", Propagation::AsIs}, {"flow", Propagation::Flow}, {"lasso", Propagation::Lasso}},
             "How the annotation follows to later frames");
    v.field("max_distance", f.maxDistance, Range{1, 100000}, "Temporal fill: farthest frame searched");
}

/// The Poisson blend's settings (solvers/poisson.h PoissonParams, with equality for the document).
struct BlendSettings {
    float epsilon = 1e-3f;
    double tolerance = 1e-6;
    int maxCycles = 50;
    solvers::PoissonParams params() const { return {epsilon, tolerance, maxCycles}; }
    bool operator==(const BlendSettings&) const = default;
};
template <class V, FieldsOf<BlendSettings> Self>
void visitFields(V& v, Self& p) {
    v.field("epsilon", p.epsilon, Range{0.0f, 1.0f}, "Pull towards R's values (0: Poisson, Perez 2003)");
    v.field("tolerance", p.tolerance, Range{1e-9, 1.0}, "Relative residual to reach");
    v.field("max_cycles", p.maxCycles, Range{1, 1000}, "Most multigrid cycles");
}

struct RetimeDocument {
    MediaRef input;
    std::vector<RetimeObject> objects;
    std::vector<std::string> order;  // compositing order, front to back (default: the objects' order)
    std::vector<Fill> fills;
    bool autoFill = true;            // temporal fill of the mismatches no tool covers
    int autoFillDistance = 60;
    bool staticCamera = false;       // the temporal fill does not align frames (skips the homography)
    PropagationParams propagation;
    BlendSettings poisson;
    vision::BackgroundMotionParams backgroundMotion;
    vision::InterpolateParams interpolation;
    int stillFrame = 0;
    std::optional<double> fps;
    bool operator==(const RetimeDocument&) const = default;
};
template <class V, FieldsOf<RetimeDocument> Self>
void visitFields(V& v, Self& d) {
    v.required("input", d.input, "The clip");
    v.field("objects", d.objects, "Selected objects");
    v.field("order", d.order, "Compositing order of object ids, front to back");
    v.field("fills", d.fills, "Reconstruction tools");
    v.field("auto_fill", d.autoFill, "Temporal fill of the mismatches no tool covers");
    v.field("auto_fill_distance", d.autoFillDistance, Range{1, 100000}, "Farthest frame the automatic fill searches");
    v.field("static_camera", d.staticCamera, "The camera does not move: the temporal fill copies without alignment");
    v.field("propagation", d.propagation, "Mask propagation settings");
    v.field("poisson", d.poisson, "Poisson blend of the fills");
    v.field("background_motion", d.backgroundMotion, "Camera motion estimation of the temporal fill");
    v.field("interpolation", d.interpolation, "In-between frames of \"interpolated\" sampling");
    v.field("still_frame", d.stillFrame, Range{0, 100000000}, "Output frame of a still output");
    v.field("fps", d.fps, Range{0.001, 1000.0}, "Output frame rate (default: the clip's)");
}

/// Read and check a retime document: ids unique and non-empty, rect of 4 values with positive
/// size, points of 2 values, lasso keys with equal point counts and increasing frames, time and
/// shift keys with increasing t, duplicates naming an existing non-duplicate object, the order a
/// permutation of (a subset of) the ids, shutter weights not all 0.
Expected<RetimeDocument> readRetimeDocument(const LoadedDocument& doc);

/// Every point and rectangle of the document against the clip's frame (width × height): within
/// the frame and a margin of one frame size on each side (x from −w to 2w, y from −h to 2h), as in
/// motion blur; a patch offset at most 3w × 3h. The error names the field's pointer.
Status checkCoordinatesInFrame(const RetimeDocument& d, int width, int height, const JsonLocation& root);

/// Compositing order as indices into objects, front to back.
std::vector<int> compositingOrder(const RetimeDocument& d);

/// The index of the object with this id, or -1.
int findObject(const RetimeDocument& d, const std::string& id);

/// The object whose masks `o` uses (itself, or its source for a duplicate).
const RetimeObject& maskOwner(const RetimeDocument& d, const RetimeObject& o);

/// The spatial shift of an object at output time t (linear between keys, clamped).
glm::vec2 evaluateShift(const std::vector<ShiftKey>& keys, double t);

/// A lasso's polygon at frame f (linear between keys); empty outside its keys.
std::vector<glm::vec2> lassoAt(const std::vector<LassoKey>& keys, double f);

std::vector<glm::vec2> toVec2(const Points& p);

}  // namespace tl::retime
