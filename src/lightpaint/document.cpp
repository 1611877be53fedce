#include "lightpaint/document.h"

#include "core/document/schema.h"

#include <set>

namespace tl::lightpaint {

namespace {

template <class V, FieldsOf<LightpaintDocument> Self>
void visitRoot(V& v, Self& d) {
    v.required("capture", d.capture, "The capture the painting uses");
    v.field("exposure", d.exposure, Range{0.0f, 100000.0f}, "Global exposure (ambient and lights)");
    v.field("ambient", d.ambient, Range{0.0f, 100000.0f}, "Ambient weight (frames)");
    v.field("relight", d.relight, "Relighting weights");
    v.field("strokes", d.strokes, "Light strokes");
    v.field("drawings", d.drawings, "Bitmaps and SVG drawings as lights");
    v.field("starburst", d.starburst, "Lens flare");
}

struct AnimationFields {
    std::string stroke;
    int frames = 48;
    double fps = 24.0;
    AnimationOutput output = AnimationOutput::Short;
    int samplesPerFrame = 8;
};

template <class V, FieldsOf<AnimationFields> Self>
void visitFields(V& v, Self& a) {
    v.required("stroke", a.stroke, "Stroke whose path the light follows");
    v.field("frames", a.frames, Range{1, 100000}, "Output frames");
    v.field("fps", a.fps, Range{0.001, 1000.0}, "Output frame rate");
    v.choice("output", a.output, {{"short", AnimationOutput::Short}, {"accumulate", AnimationOutput::Accumulate}},
             "Short exposure per frame or accumulating");
    v.field("samples_per_frame", a.samplesPerFrame, Range{1, 10000}, "Point lights per frame");
}

}  // namespace

Expected<LightpaintDocument> readLightpaintDocument(const LoadedDocument& doc) {
    LightpaintDocument d;
    FieldReader r(doc.root, doc.at());
    visitRoot(r, d);
    if (!r.status()) return r.status().error();
    const JsonLocation at = doc.at();
    // Every field is read (types, ranges) before anything is checked across fields.
    AnimationFields animation;
    const bool animated = doc.root.contains("animation") && !doc.root["animation"].is_null();
    if (animated)
        if (Status s = readFields(doc.root["animation"], animation, at.child("animation")); !s) return s.error();
    if (d.capture.videos.empty() && !d.capture.bundle)
        return at.child("capture").error("needs \"videos\" (capture videos) or \"bundle\" (a prepared capture folder).");
    std::set<std::string> ids;
    for (std::size_t i = 0; i < d.strokes.size(); ++i) {
        const Stroke& s = d.strokes[i];
        const JsonLocation sa = at.child("strokes").child(i);
        if (s.points.empty()) return sa.child("points").error("is empty; a stroke needs at least one point.");
        if (!s.id.empty() && !ids.insert(s.id).second) return sa.child("id").error(quotedValue(s.id) + " is used by another stroke.");
        for (std::size_t k = 0; k < s.points.size(); ++k) {
            if (s.points[k].color.size() != 3)
                return sa.child("points").child(k).child("color").error("has " + std::to_string(s.points[k].color.size()) +
                                                                        " values; expected [r, g, b].");
            if (s.speedSensitive && !s.points[k].t)
                return sa.child("points").child(k).error("has no \"t\"; a speed-sensitive stroke needs the time of every point.");
        }
    }
    for (std::size_t i = 0; i < d.drawings.size(); ++i) {
        const Drawing& g = d.drawings[i];
        const JsonLocation ga = at.child("drawings").child(i);
        if (!g.rect.empty() && (g.rect.size() != 4 || g.rect[2] <= 0 || g.rect[3] <= 0))
            return ga.child("rect").error("must be [x, y, w, h] with w, h > 0.");
        if (g.color.size() != 3) return ga.child("color").error("must be [r, g, b].");
    }
    if (animated) {
        const auto& j = doc.root["animation"];
        const JsonLocation aa = at.child("animation");
        const AnimationFields& f = animation;
        Animation a;
        a.stroke = f.stroke;
        a.frames = f.frames;
        a.fps = f.fps;
        a.output = f.output;
        a.samplesPerFrame = f.samplesPerFrame;
        if (j.contains("progress")) {
            auto t = trackFromJson<float>(j["progress"], aa.child("progress").pointer);
            if (!t) return Error::badInput(quoted(doc.path) + ": " + t.error().message);
            a.progress = *t;
        }
        if (!ids.count(a.stroke)) return aa.child("stroke").error("is " + quotedValue(a.stroke) + "; no stroke has that id.");
        d.animation = std::move(a);
    }
    return d;
}

nlohmann::json writeLightpaintDocument(const LightpaintDocument& d) {
    FieldWriter w;
    visitRoot(w, d);
    nlohmann::json j = std::move(w.json());
    if (d.animation) {
        const Animation& a = *d.animation;
        AnimationFields f{a.stroke, a.frames, a.fps, a.output, a.samplesPerFrame};
        nlohmann::json aj = writeFields(f);
        if (!a.progress.empty()) aj["progress"] = trackToJson(a.progress);
        j["animation"] = aj;
    }
    return j;
}

nlohmann::json lightpaintDocumentSchema() {
    SchemaWriter w;
    const LightpaintDocument defaults;
    visitRoot(w, defaults);
    nlohmann::json fields = w.fields();
    nlohmann::json animation = fieldSchema(AnimationFields{});
    animation.push_back({{"key", "progress"}, {"kind", "track"}, {"default", nullptr},
                         {"description", "Progress 0…1 along the path over the output frames (empty: linear)"}});
    fields.push_back({{"key", "animation"}, {"kind", "object"}, {"optional", true}, {"default", nullptr},
                      {"description", "A light moving along a stroke's path"}, {"fields", animation}});
    return fields;
}

}  // namespace tl::lightpaint
