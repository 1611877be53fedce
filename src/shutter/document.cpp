#include "shutter/document.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/document/frame_bounds.h"
#include "core/geometry/polyline.h"
#include "shutter/presets.h"

namespace tl::shutter {

namespace {

/// "influence_radius": "infinite" → kInfiniteRadius; a negative number is out of range.
Status normalizeRadii(nlohmann::json& j, const JsonLocation& at) {
    if (!j.contains("shutters") || !j["shutters"].is_array()) return {};
    auto& sh = j["shutters"];
    for (std::size_t i = 0; i < sh.size(); ++i) {
        if (!sh[i].is_object() || !sh[i].contains("annotations") || !sh[i]["annotations"].is_array()) continue;
        auto& an = sh[i]["annotations"];
        for (std::size_t k = 0; k < an.size(); ++k) {
            if (!an[k].is_object() || !an[k].contains("influence_radius")) continue;
            auto& r = an[k]["influence_radius"];
            JsonLocation here = at.child("shutters").child(i).child("annotations").child(k).child("influence_radius");
            if (r.is_string()) {
                if (r.get<std::string>() != "infinite")
                    return here.error("is " + jsonExcerpt(r) + "; expected a fraction of the frame diagonal (0 to 100) or \"infinite\".");
                r = kInfiniteRadius;
            } else if (r.is_number() && r.get<double>() < 0) {
                return here.error("is " + jsonExcerpt(r) + "; expected a fraction of the frame diagonal (0 to 100) or \"infinite\".");
            }
        }
    }
    return {};
}

Status checkWeights(std::vector<float>& w, const std::string& preset, int window, const JsonLocation& at, bool isDefault) {
    if (w.empty() && !preset.empty()) {
        auto p = findPreset(preset);
        if (!p) return at.child("preset").error("names no preset: " + p.error().message);
        auto s = generateShutter(*p, window);
        if (!s) return at.child("preset").error(s.error().message);
        w = s->weights;
        return {};
    }
    if (w.empty() && isDefault) {
        w.assign(static_cast<std::size_t>(window), 1.f);
        return {};
    }
    if (static_cast<int>(w.size()) != window)
        return at.child("weights").error("has " + std::to_string(w.size()) + " values; the window holds " + std::to_string(window) + " frames.");
    return {};
}

Status checkShutter(Shutter& s, int window, const JsonLocation& at, bool isDefault) {
    if (Status st = checkWeights(s.weights, s.preset, window, at, isDefault); !st) return st;
    for (std::size_t k = 0; k < s.keys.size(); ++k) {
        JsonLocation kat = at.child("keys").child(k);
        if (static_cast<int>(s.keys[k].weights.size()) != window)
            return kat.child("weights").error("has " + std::to_string(s.keys[k].weights.size()) + " values; the window holds " + std::to_string(window) + " frames.");
        if (k > 0 && !(s.keys[k].t > s.keys[k - 1].t)) return kat.child("t").error("must be later than the previous key's.");
    }
    if (isDefault && !s.annotations.empty())
        return at.child("annotations").error("must be empty: the default shutter applies away from every annotation (give the annotations to a shutter of \"shutters\").");
    for (std::size_t a = 0; a < s.annotations.size(); ++a) {
        const Annotation& an = s.annotations[a];
        JsonLocation aat = at.child("annotations").child(a);
        if (an.keys.empty()) return aat.child("keys").error("must hold at least one key.");
        if (an.start && an.end && *an.end < *an.start) return aat.child("end").error("is before \"start\".");
        for (std::size_t k = 0; k < an.keys.size(); ++k) {
            const AnnotationKey& key = an.keys[k];
            JsonLocation kat = aat.child("keys").child(k);
            if (k > 0 && !(key.t > an.keys[k - 1].t)) return kat.child("t").error("must be later than the previous key's.");
            for (std::size_t p = 0; p < key.points.size(); ++p)
                if (key.points[p].size() != 2) return kat.child("points").child(p).error("must be a point [x, y].");
            if (key.position.size() != 2) return kat.child("position").error("must be an offset [dx, dy].");
            std::size_t need = an.kind == AnnotationKind::Lasso ? 3 : 1;
            if (k == 0 && key.points.size() < need)
                return kat.child("points").error(an.kind == AnnotationKind::Lasso ? "must hold at least 3 points for a lasso."
                                                                                  : "must hold at least one point.");
            if (k > 0 && !key.points.empty() && key.points.size() < need)
                return kat.child("points").error("must hold at least 3 points for a lasso (or none, to keep the previous shape).");
        }
    }
    return {};
}

}  // namespace

Expected<ShutterDocument> parseShutterDocument(const nlohmann::json& fieldsIn, const JsonLocation& at) {
    nlohmann::json fields = fieldsIn;
    if (!fields.is_object()) return at.error("must be an object.");
    if (Status s = normalizeRadii(fields, at); !s) return s.error();
    ShutterDocument d;
    if (Status s = readFields(fields, d, at); !s) return s.error();
    if (!d.source.fullyExposed && !d.source.inBetween) {
        const int k = static_cast<int>(std::ceil(360.0 / d.source.shutterAngle - 1e-9)) - 1;
        if (k > kMaxInBetween) {
            std::ostringstream os;
            os << "is " << d.source.shutterAngle << "°, which needs " << k << " in-between frames per input frame; "
               << "timelight makes at most " << kMaxInBetween << ": set \"in_between\" (0 to " << kMaxInBetween
               << ") to choose how many.";
            return at.child("source").child("shutter_angle").error(os.str());
        }
    }
    if (Status s = checkShutter(d.defaultShutter, d.window, at.child("default_shutter"), true); !s) return s.error();
    for (std::size_t i = 0; i < d.shutters.size(); ++i)
        if (Status s = checkShutter(d.shutters[i], d.window, at.child("shutters").child(i), false); !s) return s.error();
    for (std::size_t i = 1; i < d.output.frames.size(); ++i)
        if (d.output.frames[i] <= d.output.frames[i - 1])
            return at.child("output").child("frames").child(i).error("must be larger than the previous frame (M is increasing).");
    return d;
}

Expected<ShutterDocument> readShutterDocument(const LoadedDocument& doc) {
    nlohmann::json fields = doc.root;
    fields.erase("timelight");
    fields.erase("mode");
    return parseShutterDocument(fields, doc.at());
}

nlohmann::json shutterDocumentJson(const ShutterDocument& d) {
    nlohmann::json j = writeFields(d);
    for (auto& s : j["shutters"])
        for (auto& a : s["annotations"])
            if (a["influence_radius"].get<double>() < 0) a["influence_radius"] = "infinite";
    return j;
}

void resampleToCommonCount(std::vector<glm::vec2>& a, std::vector<glm::vec2>& b, bool closed) {
    const int n = static_cast<int>(std::max(a.size(), b.size()));
    auto resample = [&](std::vector<glm::vec2>& p) {
        if (p.size() < 2) {
            p.assign(static_cast<std::size_t>(n), p.empty() ? glm::vec2(0) : p[0]);
            return;
        }
        if (closed) {
            std::vector<glm::vec2> ring = p;
            ring.push_back(p[0]);
            ring = resampleCount(ring, n + 1);
            ring.pop_back();
            p = ring;
        } else {
            p = resampleCount(p, n);
        }
    };
    resample(a);
    resample(b);
}

bool annotationActive(const Annotation& a, double t) {
    return (!a.start || t >= *a.start) && (!a.end || t <= *a.end) && !a.keys.empty();
}

namespace {
std::vector<glm::vec2> keyPoints(const Annotation& a, std::size_t k) {
    for (std::size_t i = k + 1; i-- > 0;)
        if (!a.keys[i].points.empty()) {
            std::vector<glm::vec2> p;
            for (const auto& q : a.keys[i].points) p.emplace_back(q[0], q[1]);
            return p;
        }
    return {};
}
}  // namespace

AnnotationKey interpolatedKey(const Annotation& a, double t) {
    AnnotationKey out;
    out.t = t;
    if (a.keys.empty()) return out;
    std::size_t k = 0;
    while (k + 1 < a.keys.size() && a.keys[k + 1].t <= t) ++k;
    const AnnotationKey& k0 = a.keys[k];
    std::vector<glm::vec2> p0 = keyPoints(a, k);
    float u = 0.f;
    const AnnotationKey* k1 = nullptr;
    std::vector<glm::vec2> p1;
    if (k + 1 < a.keys.size() && t > k0.t) {
        k1 = &a.keys[k + 1];
        u = static_cast<float>((t - k0.t) / (k1->t - k0.t));
        if (k0.interp == KeyInterp::Step) u = 0.f;
        else if (k0.interp == KeyInterp::Smooth) u = u * u * (3.f - 2.f * u);
        p1 = keyPoints(a, k + 1);
    }
    if (t < k0.t) u = 0.f;  // before the first key: clamped
    std::vector<glm::vec2> pts = p0;
    glm::vec2 pos(k0.position[0], k0.position[1]);
    float scale = k0.scale, rot = k0.rotation, w = k0.width.value_or(a.width);
    if (k1 && u > 0.f) {
        resampleToCommonCount(p0, p1, a.kind == AnnotationKind::Lasso);
        pts.resize(p0.size());
        for (std::size_t i = 0; i < p0.size(); ++i) pts[i] = p0[i] + (p1[i] - p0[i]) * u;
        pos += (glm::vec2(k1->position[0], k1->position[1]) - pos) * u;
        scale += (k1->scale - scale) * u;
        rot += (k1->rotation - rot) * u;
        w += (k1->width.value_or(a.width) - w) * u;
    }
    for (const glm::vec2& q : pts) out.points.push_back({q.x, q.y});
    out.position = {pos.x, pos.y};
    out.scale = scale;
    out.rotation = rot;
    out.width = w;
    out.interp = k0.interp;
    return out;
}

AnnotationShape evaluateAnnotation(const Annotation& a, double t, int width, int height) {
    AnnotationShape out;
    out.kind = a.kind;
    const double diag = std::hypot(double(width), double(height));
    out.radiusPx = a.infinite() ? -1.0 : a.influenceRadius * diag;
    if (a.keys.empty()) return out;
    const AnnotationKey key = interpolatedKey(a, t);
    std::vector<glm::vec2> pts;
    for (const auto& q : key.points) pts.emplace_back(q[0], q[1]);
    const glm::vec2 pos(key.position[0], key.position[1]);
    const float scale = key.scale, rot = key.rotation, w = *key.width;
    glm::vec2 centre(0.f);
    for (const auto& p : pts) centre += p;
    if (!pts.empty()) centre /= static_cast<float>(pts.size());
    const float rad = rot * 3.14159265358979f / 180.f, cs = std::cos(rad), sn = std::sin(rad);
    for (auto& p : pts) {
        glm::vec2 d = (p - centre) * scale;
        p = centre + glm::vec2(cs * d.x - sn * d.y, sn * d.x + cs * d.y) + pos;
    }
    out.points = std::move(pts);
    out.width = w * scale;
    return out;
}

temporal::ShutterFunction evaluateShutter(const Shutter& s, double t, const temporal::InterpolationParams& p) {
    if (s.keys.empty()) return {s.weights};
    if (t <= s.keys.front().t) return {s.keys.front().weights};
    if (t >= s.keys.back().t) return {s.keys.back().weights};
    std::size_t k = 0;
    while (k + 1 < s.keys.size() && s.keys[k + 1].t <= t) ++k;
    const auto& a = s.keys[k];
    const auto& b = s.keys[k + 1];
    float u = static_cast<float>((t - a.t) / (b.t - a.t));
    return temporal::interpolateShutters({a.weights}, {b.weights}, u, p);
}

int outputFrameCount(const ShutterDocument& d, int inputFrames) {
    const int last = inputFrames - d.window;  // the last t whose window fits
    if (last < 0) return 0;
    if (!d.output.frames.empty()) {
        int n = 0;
        for (int f : d.output.frames)
            if (f <= last) ++n;
        return n;
    }
    if (d.output.first > last) return 0;
    int n = (last - d.output.first) / d.output.step + 1;
    if (d.output.count) n = std::min(n, *d.output.count);
    return n;
}

int outputToInput(const ShutterDocument& d, int i) {
    if (!d.output.frames.empty()) return d.output.frames[static_cast<std::size_t>(i)];
    return d.output.first + i * d.output.step;
}

Status checkCoordinatesInFrame(const ShutterDocument& d, int width, int height, const JsonLocation& root) {
    const FrameBounds bounds{width, height, "frame"};
    for (std::size_t i = 0; i < d.shutters.size(); ++i)
        for (std::size_t a = 0; a < d.shutters[i].annotations.size(); ++a) {
            const JsonLocation at = root.child("shutters").child(i).child("annotations").child(a).child("keys");
            const std::vector<AnnotationKey>& keys = d.shutters[i].annotations[a].keys;
            for (std::size_t k = 0; k < keys.size(); ++k) {
                if (Status s = bounds.points(keys[k].points, at.child(k).child("points")); !s) return s;
                if (keys[k].position.size() == 2)
                    if (Status s = bounds.displacement(keys[k].position[0], keys[k].position[1], at.child(k).child("position")); !s)
                        return s;
            }
        }
    return {};
}

}  // namespace tl::shutter
