#pragma once
// The light-painting document (mode "lightpaint"): what the artist made — the capture it paints
// with, strokes, drawings, effects, an animation — and nothing derived (the capture bundle is
// in the project's cache). docs/project-format.md, section `## mode "lightpaint"`, lists every
// field with its default and range.
#include <optional>
#include <string>
#include <vector>

#include "core/document/document.h"
#include "core/keyframes/track.h"
#include "lightpaint/capture/prepare.h"
#include "lightpaint/relight/relighter.h"

namespace tl::lightpaint {

/// Where the lighting comes from: capture videos (one per depth layer) prepared into the
/// project's cache, or an exported bundle folder (`prepare -o`).
struct CaptureRef {
    std::vector<MediaRef> videos;
    std::optional<std::string> bundle;
    PrepareParams prepare;
    bool operator==(const CaptureRef&) const = default;
};

template <class V, FieldsOf<CaptureRef> Self>
void visitFields(V& v, Self& c) {
    v.field("videos", c.videos, "Capture videos, one per depth layer");
    v.field("bundle", c.bundle, "A prepared capture folder (instead of videos)");
    v.field("prepare", c.prepare, "Preparation parameters");
}

/// A control point of a stroke; properties are interpolated linearly in arc length between them.
struct ControlPoint {
    float x = 0, y = 0;                    // px
    std::vector<float> color{1, 1, 1};     // tint of the white capture light (linear RGB)
    float intensity = 1.0f;                // per sample, relative to one frame's exposure
    float thickness = 3.0f;                // visible trail width (px)
    std::optional<float> depth;            // 3D sculpting: the light's depth (layer 0 ≈ 1)
    std::optional<double> t;               // seconds, for speed-sensitive strokes
    bool operator==(const ControlPoint&) const = default;
};

template <class V, FieldsOf<ControlPoint> Self>
void visitFields(V& v, Self& p) {
    v.required("x", p.x, Range{-1e5f, 1e5f}, "Position x (px)");
    v.required("y", p.y, Range{-1e5f, 1e5f}, "Position y (px)");
    v.field("color", p.color, Range{0.0f, 1000.0f}, "Tint (linear RGB)");
    v.field("intensity", p.intensity, Range{0.0f, 10000.0f}, "Light per sample, in frames of exposure");
    v.field("thickness", p.thickness, Range{0.0f, 500.0f}, "Visible trail width (px)");
    v.field("depth", p.depth, Range{0.01f, 100.0f}, "Depth for 3D sculpting");
    v.field("t", p.t, Range{0.0, 1e9}, "Time the pointer was here (s), for speed-sensitive strokes");
}

enum class StrokeKind { Polyline, Spline };

struct Stroke {
    std::string id;
    StrokeKind kind = StrokeKind::Polyline;
    std::vector<ControlPoint> points;
    float spacingPx = 2.0f;        // point lights every spacing px along the stroke
    bool speedSensitive = false;   // slow = brighter: intensity × dwell time × speed_fps
    float speedFps = 30.0f;        // frames of exposure per second of dwell
    float trail = 1.0f;            // visible light trail brightness (0: only its illumination)
    bool operator==(const Stroke&) const = default;
};

template <class V, FieldsOf<Stroke> Self>
void visitFields(V& v, Self& s) {
    v.field("id", s.id, "Stable id");
    v.choice("kind", s.kind, {{"polyline", StrokeKind::Polyline}, {"spline", StrokeKind::Spline}}, "Path through the points");
    v.required("points", s.points, "Control points");
    v.field("spacing_px", s.spacingPx, Range{0.1f, 1000.0f}, "Sample spacing (px)");
    v.field("speed_sensitive", s.speedSensitive, "Brightness follows the drawing speed");
    v.field("speed_fps", s.speedFps, Range{0.001f, 10000.0f}, "Exposure frames per second of dwell");
    v.field("trail", s.trail, Range{0.0f, 10000.0f}, "Visible trail brightness");
}

/// A drawing whose pixels become point lights: a bitmap (PNG, EXR, ...) or an SVG rasterized
/// at the placement's size.
struct Drawing {
    std::string path;
    std::vector<float> rect;          // [x, y, w, h] px; empty: the whole frame
    float stepPx = 2.0f;              // one light per step × step pixels
    float intensity = 1.0f;           // per light, frames of exposure
    std::vector<float> color{1, 1, 1};
    float threshold = 0.05f;          // pixels darker than this (value × alpha) give no light
    float trail = 1.0f;               // the drawing itself visible, this bright
    bool operator==(const Drawing&) const = default;
};

template <class V, FieldsOf<Drawing> Self>
void visitFields(V& v, Self& d) {
    v.required("path", d.path, "Bitmap or SVG file, relative to the project");
    v.field("rect", d.rect, Range{-100000.0f, 100000.0f}, "Placement [x, y, w, h] (px)");
    v.field("step_px", d.stepPx, Range{1.0f, 1000.0f}, "Light spacing (px)");
    v.field("intensity", d.intensity, Range{0.0f, 10000.0f}, "Light per pixel-light");
    v.field("color", d.color, Range{0.0f, 1000.0f}, "Tint (linear RGB)");
    v.field("threshold", d.threshold, Range{0.0f, 1.0f}, "Darkest pixel that is a light");
    v.field("trail", d.trail, Range{0.0f, 10000.0f}, "Visible drawing brightness");
}

/// Lens flare: a starburst kernel from an N-blade aperture, convolved with the stroke light.
struct Starburst {
    bool enabled = false;
    int blades = 6;
    float sizePx = 48.0f;        // kernel radius
    float strength = 0.5f;       // of the convolved light added
    float rotationDeg = 0.0f;
    bool operator==(const Starburst&) const = default;
};

template <class V, FieldsOf<Starburst> Self>
void visitFields(V& v, Self& s) {
    v.field("enabled", s.enabled, "Add the starburst");
    v.field("blades", s.blades, Range{3, 16}, "Aperture blades");
    v.field("size_px", s.sizePx, Range{4.0f, 1024.0f}, "Kernel radius (px)");
    v.field("strength", s.strength, Range{0.0f, 100.0f}, "Amount of flare");
    v.field("rotation_deg", s.rotationDeg, Range{-360.0f, 360.0f}, "Aperture rotation");
}

enum class AnimationOutput { Short, Accumulate };

/// A light moving along a stroke's path over the output frames.
struct Animation {
    std::string stroke;              // id of the stroke whose path the light follows
    int frames = 48;
    double fps = 24.0;
    AnimationOutput output = AnimationOutput::Short;
    int samplesPerFrame = 8;         // point lights per output frame
    FloatTrack progress;             // 0…1 along the path over frame numbers; empty: linear 0 → 1
    bool operator==(const Animation&) const = default;
};

struct LightpaintDocument {
    CaptureRef capture;
    float exposure = 1.0f;           // global: scales the ambient and every light
    float ambient = 1.0f;            // ambient image weight (frames of ambient exposure)
    RelightParams relight;
    std::vector<Stroke> strokes;
    std::vector<Drawing> drawings;
    Starburst starburst;
    std::optional<Animation> animation;
    bool operator==(const LightpaintDocument&) const = default;
};

/// Read and validate (JSON pointers in every error); the frame size is checked at render.
Expected<LightpaintDocument> readLightpaintDocument(const LoadedDocument& doc);
/// The document's fields as JSON (for saveDocument).
nlohmann::json writeLightpaintDocument(const LightpaintDocument& d);
/// The document's fields for editors (core/document/schema.h).
nlohmann::json lightpaintDocumentSchema();

}  // namespace tl::lightpaint
