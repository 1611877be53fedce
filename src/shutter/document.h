#pragma once
// The shutter document (mode "shutter", dissertation chapter 4): per-pixel virtual shutters on a
// fully exposed clip. Output frame i is
//
//   O(i) = F(M(i)),   F_p(t) = Σ_{τ=0}^{Τ} q_{p,t}(τ) V(t + τ)_p   (÷ e(q) when normalize)
//
// with q the displacement interpolation (temporal/interpolation.h) of the shutters at the pixel's
// coefficients c_{p,t}. The coefficients come from the annotations active at t: each shutter's
// scribbles (thick polylines) and lassos are constraints of that shutter; pixels farther than
// every annotation's influence radius are constraints of the default shutter; the solvers'
// diffusion spreads them over the frame (shutter/coefficients.h). Without annotations the default
// shutter applies everywhere.
//
// Keyframes: an annotation's keys set its shape points, position offset, size (scale about the
// shape's centroid) and orientation (rotation about it); between keys they interpolate (shapes
// with different point counts after resampling both by arc length to the larger count). A
// shutter's weight keys interpolate by displacement, like the spatial interpolation.
//
// The format: docs/project-format.md, section mode "shutter"; design choices: docs/shutter.md.
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "core/document/document.h"
#include "solvers/diffusion.h"
#include "temporal/interpolation.h"
#include "temporal/shutter_function.h"
#include "temporal/temporal_sum.h"
#include "vision/interpolate.h"

namespace tl::shutter {

enum class AnnotationKind { Scribble, Lasso };
enum class KeyInterp { Step, Linear, Smooth };

/// One keyframe of an annotation. Empty points: the previous key's shape (the first key must
/// have one).
struct AnnotationKey {
    double t = 0.0;                         // input frame
    std::vector<std::vector<float>> points;  // [[x, y], ...] in pixels of the input
    std::vector<float> position = {0.f, 0.f};  // offset [dx, dy] in pixels
    float scale = 1.f;                       // size, about the shape's centroid
    float rotation = 0.f;                    // orientation, degrees clockwise (y down)
    std::optional<float> width;              // scribble thickness at this key (px); default the annotation's
    KeyInterp interp = KeyInterp::Linear;    // towards the next key
    bool operator==(const AnnotationKey&) const = default;
};

template <class V, FieldsOf<AnnotationKey> Self>
void visitFields(V& v, Self& k) {
    v.required("t", k.t, Range{-1e9, 1e9}, "Input frame of this key");
    v.field("points", k.points, Range{-1e6f, 1e6f}, "Shape points [[x, y], ...] in pixels");
    v.field("position", k.position, Range{-1e6f, 1e6f}, "Offset [dx, dy] in pixels");
    v.field("scale", k.scale, Range{0.f, 1000.f}, "Size about the centroid");
    v.field("rotation", k.rotation, Range{-36000.f, 36000.f}, "Orientation in degrees");
    v.field("width", k.width, Range{0.f, 10000.f}, "Scribble thickness at this key (px)");
    v.choice("interp", k.interp, {{"step", KeyInterp::Step}, {"linear", KeyInterp::Linear}, {"smooth", KeyInterp::Smooth}},
             "Interpolation towards the next key");
}

constexpr double kInfiniteRadius = -1.0;  // "influence_radius": "infinite"

struct Annotation {
    AnnotationKind kind = AnnotationKind::Scribble;
    float width = 24.f;                   // scribble thickness (px)
    double influenceRadius = 0.15;        // fraction of the frame diagonal; kInfiniteRadius = pure diffusion
    std::optional<double> start, end;     // active input frames [start, end]; absent: unbounded
    std::vector<AnnotationKey> keys;      // at least one
    bool infinite() const { return influenceRadius < 0; }
    bool operator==(const Annotation&) const = default;
};

template <class V, FieldsOf<Annotation> Self>
void visitFields(V& v, Self& a) {
    v.choice("kind", a.kind, {{"scribble", AnnotationKind::Scribble}, {"lasso", AnnotationKind::Lasso}}, "Scribble or lasso");
    v.field("width", a.width, Range{0.f, 10000.f}, "Scribble thickness (px)");
    v.field("influence_radius", a.influenceRadius, Range{-1.0, 100.0},
            "Reach as a fraction of the frame diagonal, or \"infinite\"");
    v.field("start", a.start, Range{-1e9, 1e9}, "First input frame it is active");
    v.field("end", a.end, Range{-1e9, 1e9}, "Last input frame it is active");
    v.required("keys", a.keys, "Keyframes");
}

struct WeightKey {
    double t = 0.0;
    std::vector<float> weights;
    bool operator==(const WeightKey&) const = default;
};

template <class V, FieldsOf<WeightKey> Self>
void visitFields(V& v, Self& k) {
    v.required("t", k.t, Range{-1e9, 1e9}, "Input frame of this key");
    v.field("weights", k.weights, Range{0.f, 1.f}, "Shutter weights at this key");
}

struct Shutter {
    std::string name;
    std::string preset;                  // a resources/shutters preset filling `weights` when it is absent
    std::vector<float> weights;          // window values in [0, 1]
    std::vector<WeightKey> keys;         // keyframed weights (displacement-interpolated); empty: static
    std::vector<Annotation> annotations; // ignored on the default shutter
    bool operator==(const Shutter&) const = default;
};

template <class V, FieldsOf<Shutter> Self>
void visitFields(V& v, Self& s) {
    v.field("name", s.name, "Shown in the editor");
    v.field("preset", s.preset, "Preset of resources/shutters the weights came from");
    v.field("weights", s.weights, Range{0.f, 1.f}, "Weight s(tau) of input frame t+tau, tau = 0..T");
    v.field("keys", s.keys, "Keyframed weights");
    v.field("annotations", s.annotations, "Scribbles and lassos where this shutter applies");
}

struct OutputMapping {
    int first = 0;                      // M(i) = first + i·step
    int step = 1;
    std::optional<int> count;           // output frames; default as many as fit
    std::vector<int> frames;            // explicit M (increasing); overrides first/step/count
    std::optional<double> fps;          // default source rate / step
    bool operator==(const OutputMapping&) const = default;
};

template <class V, FieldsOf<OutputMapping> Self>
void visitFields(V& v, Self& m) {
    v.field("first", m.first, Range{0, 100000000}, "M(0)");
    v.field("step", m.step, Range{1, 100000}, "Input frames between output frames");
    v.field("count", m.count, Range{1, 100000000}, "Output frames");
    v.field("frames", m.frames, Range{0, 100000000}, "Explicit input frame of each output frame");
    v.field("fps", m.fps, Range{0.001, 1000.0}, "Output frame rate");
}

struct InterpolationSettings {
    temporal::InterpolationMethod method = temporal::InterpolationMethod::Lut;
    int iterations = 9;
    int lutResolution = 0;       // 0: ShutterLut::defaultResolution
    bool aggregate2x2 = false;   // coefficients and interpolation at half resolution
    bool operator==(const InterpolationSettings&) const = default;
};

template <class V, FieldsOf<InterpolationSettings> Self>
void visitFields(V& v, Self& s) {
    v.choice("method", s.method,
             {{"lut", temporal::InterpolationMethod::Lut}, {"exact", temporal::InterpolationMethod::Exact},
              {"naive", temporal::InterpolationMethod::Naive}},
             "Tabulated, exact with search-space shrinking, or exact without");
    v.field("iterations", s.iterations, Range{1, 24}, "Bisection steps (error 2^-(n+1))");
    v.field("lut_resolution", s.lutResolution, Range{0, 4096}, "Coefficient steps of the LUT (0: default)");
    v.field("aggregate_2x2", s.aggregate2x2, "Coefficients and interpolation per 2x2 block");
}

/// The most in-between frames made per input frame. Each is a flow-interpolated float frame kept
/// in memory with its neighbours and written to the cache, so time, memory and disk grow with k:
/// measured in docs/shutter.md ("Bounds"). 15 is a 22.5° source shutter.
constexpr int kMaxInBetween = 15;

struct FullExposure {
    bool fullyExposed = true;          // the clip's shutter never closes (high-frame-rate capture)
    double shutterAngle = 180.0;       // the source's shutter angle when not fully exposed (degrees)
    std::optional<int> inBetween;      // in-between frames per input frame; default from the angle
    std::optional<double> fps;         // the source's frame rate; default the container's
    vision::InterpolateParams interpolate;
    bool operator==(const FullExposure&) const = default;
};

template <class V, FieldsOf<FullExposure> Self>
void visitFields(V& v, Self& f) {
    v.field("fully_exposed", f.fullyExposed, "The clip's shutter never closes");
    v.field("shutter_angle", f.shutterAngle, Range{1.0, 360.0}, "The source's shutter angle (degrees)");
    v.field("in_between", f.inBetween, Range{0, kMaxInBetween}, "Synthesized frames per input frame");
    v.field("fps", f.fps, Range{0.001, 100000.0}, "The source's frame rate");
    v.field("interpolate", f.interpolate, "Frame interpolation settings");
}

/// The shutter document's diffusion: the text's pass, then conjugate gradients preconditioned by
/// V-cycles to a relative residual of 1e-4 (about three iterations). The pass alone lags a ramp
/// between two constraints (two deltas 15 frames apart: the middle rows 2.1 frames late, 27 dB
/// against the true rolling shutter); converged, the coefficients are within about 1e-3 (≥ 60 dB;
/// docs/shutter.md). `"converged": false` in a document asks for the pass alone.
inline solvers::DiffusionParams shutterDiffusionDefaults() {
    solvers::DiffusionParams p;
    p.converged = true;
    p.tolerance = 1e-4;
    return p;
}

struct ShutterDocument {
    MediaRef input;
    FullExposure source;
    int window = 16;                   // Τ + 1
    bool normalize = true;             // divide by e(q)
    OutputMapping output;
    int stillFrame = 0;                // the output frame a still output shows
    Shutter defaultShutter;            // weights default: a box over the window
    std::vector<Shutter> shutters;
    InterpolationSettings interpolation;
    solvers::DiffusionParams diffusion = shutterDiffusionDefaults();
    bool operator==(const ShutterDocument&) const = default;
};

template <class V, FieldsOf<ShutterDocument> Self>
void visitFields(V& v, Self& d) {
    v.required("input", d.input, "The clip");
    v.field("source", d.source, "How the clip was shot (full exposure preparation)");
    v.field("window", d.window, Range{1, 1024}, "Shutter window T+1 (input frames)");
    v.field("normalize", d.normalize, "Divide by the exposure e(q)");
    v.field("output", d.output, "Output frame mapping M");
    v.field("still_frame", d.stillFrame, Range{0, 100000000}, "Output frame of a still output");
    v.field("default_shutter", d.defaultShutter, "The shutter away from every annotation");
    v.field("shutters", d.shutters, "Additional shutters and their annotations");
    v.field("interpolation", d.interpolation, "Shutter interpolation");
    v.field("diffusion", d.diffusion, "Coefficient diffusion");
}

/// Read and validate (weights' counts against the window, key times increasing, points [x, y],
/// presets found, a first key with a shape, "infinite" radii). Errors name the file and pointer.
Expected<ShutterDocument> readShutterDocument(const LoadedDocument& doc);
/// Parse from JSON fields (the document without "timelight"/"mode"); `at` names it in errors.
Expected<ShutterDocument> parseShutterDocument(const nlohmann::json& fields, const JsonLocation& at);
/// The document's fields as JSON (saved files list every field; radii < 0 as "infinite").
nlohmann::json shutterDocumentJson(const ShutterDocument& d);
/// Every annotation key's points within the width × height frame and its margin, and its
/// position offset at most three frame sizes (core/document/frame_bounds.h); the error names the
/// pointer. The render checks it once the input's size is known.
Status checkCoordinatesInFrame(const ShutterDocument& d, int width, int height, const JsonLocation& root);

/// An annotation as it is at time t: its outline in pixels, thickness, radius in pixels.
struct AnnotationShape {
    AnnotationKind kind = AnnotationKind::Scribble;
    std::vector<glm::vec2> points;
    float width = 0.f;
    double radiusPx = 0.0;  // < 0: infinite
    bool operator==(const AnnotationShape&) const = default;
};

/// Whether the annotation is active at t, and its shape there (keys interpolated).
bool annotationActive(const Annotation& a, double t);
AnnotationShape evaluateAnnotation(const Annotation& a, double t, int width, int height);
/// The annotation's key as it is at t (its own key there, else its neighbours' interpolated:
/// points resampled to a common count, position, scale, rotation, width), so a key inserted at
/// t with it changes nothing; the editor keys an annotation with it.
AnnotationKey interpolatedKey(const Annotation& a, double t);

/// The shutter's weights at t (keys interpolated by displacement; the static weights otherwise).
temporal::ShutterFunction evaluateShutter(const Shutter& s, double t, const temporal::InterpolationParams& p = {});

/// Output frame count and M for an input of `inputFrames` frames (windows that fit).
int outputFrameCount(const ShutterDocument& d, int inputFrames);
int outputToInput(const ShutterDocument& d, int outputFrame);

/// Two polylines resampled by arc length to a common count (the larger), for interpolation.
void resampleToCommonCount(std::vector<glm::vec2>& a, std::vector<glm::vec2>& b, bool closed);

}  // namespace tl::shutter
