#include "retime/document.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/document/frame_bounds.h"

namespace tl::retime {

namespace {

Status checkPoints(const Points& pts, const JsonLocation& at, std::size_t minCount) {
    for (std::size_t i = 0; i < pts.size(); ++i)
        if (pts[i].size() != 2) return at.child(i).error("must be a point [x, y]; found " + std::to_string(pts[i].size()) + " values.");
    if (pts.size() < minCount)
        return at.error("has " + std::to_string(pts.size()) + " points; at least " + std::to_string(minCount) + " are needed.");
    return {};
}

Status checkPair(const std::vector<float>& v, const JsonLocation& at, const char* what) {
    if (v.size() != 2) return at.error(std::string("must be ") + what + " [x, y]; found " + std::to_string(v.size()) + " values.");
    return {};
}

template <class K>
Status checkIncreasing(const std::vector<K>& keys, const JsonLocation& at) {
    for (std::size_t i = 1; i < keys.size(); ++i)
        if (!(keys[i].t > keys[i - 1].t))
            return at.child(i).child("t").error("is not after the previous key's; key times must increase.");
    return {};
}

Status checkLassoKeys(const std::vector<LassoKey>& keys, const JsonLocation& at) {
    for (std::size_t i = 0; i < keys.size(); ++i) {
        if (Status s = checkPoints(keys[i].points, at.child(i).child("points"), 3); !s) return s;
        if (i > 0 && keys[i].frame <= keys[i - 1].frame)
            return at.child(i).child("frame").error("is not after the previous key's; lasso key frames must increase.");
        if (i > 0 && keys[i].points.size() != keys[0].points.size())
            return at.child(i).child("points").error("has " + std::to_string(keys[i].points.size()) +
                                                     " points; the first key has " + std::to_string(keys[0].points.size()) + ".");
    }
    return {};
}

}  // namespace

Expected<RetimeDocument> readRetimeDocument(const LoadedDocument& doc) {
    RetimeDocument d;
    if (Status s = readFields(doc.root, d, doc.at()); !s) return s.error();
    std::set<std::string> ids;
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        const RetimeObject& o = d.objects[i];
        const JsonLocation at = doc.at("/objects/" + std::to_string(i));
        if (o.id.empty()) return at.child("id").error("is empty; every object needs an id.");
        if (!ids.insert(o.id).second) return at.child("id").error("is " + quotedValue(o.id) + ", which another object already uses.");
        const bool selected = !o.masks && o.source.empty();
        if (selected) {
            if (o.rect.size() != 4)
                return at.child("rect").error("must be [x, y, w, h]; found " + std::to_string(o.rect.size()) + " values.");
            if (o.rect[2] <= 0 || o.rect[3] <= 0) return at.child("rect").error("has a width or height that is not positive.");
        }
        if (o.endFrame && *o.endFrame < o.startFrame)
            return at.child("end_frame").error("is before start_frame (" + std::to_string(o.startFrame) + ").");
        for (std::size_t k = 0; k < o.scribbles.size(); ++k)
            if (Status s = checkPoints(o.scribbles[k].points, at.child("scribbles").child(k).child("points"), 2); !s) return s.error();
        for (std::size_t k = 0; k < o.corrections.size(); ++k)
            if (Status s = checkPoints(o.corrections[k].stroke.points, at.child("corrections").child(k).child("stroke").child("points"), 1); !s)
                return s.error();
        for (std::size_t k = 0; k < o.lassos.size(); ++k) {
            if (o.lassos[k].keys.empty()) return at.child("lassos").child(k).child("keys").error("is empty.");
            if (Status s = checkLassoKeys(o.lassos[k].keys, at.child("lassos").child(k).child("keys")); !s) return s.error();
        }
        if (Status s = checkIncreasing(o.timeMap, at.child("time_map")); !s) return s.error();
        if (Status s = checkIncreasing(o.shift, at.child("shift")); !s) return s.error();
        if (!o.shutter.weights.empty()) {
            double sum = 0;
            for (float w : o.shutter.weights) sum += w;
            if (sum <= 0) return at.child("shutter").child("weights").error("sum to 0; a shutter needs a positive weight.");
        }
    }
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        const RetimeObject& o = d.objects[i];
        if (o.source.empty()) continue;
        const JsonLocation at = doc.at("/objects/" + std::to_string(i) + "/source");
        const int k = findObject(d, o.source);
        if (k < 0) return at.error("is " + quotedValue(o.source) + "; no object has that id.");
        if (!d.objects[k].source.empty()) return at.error("is " + quotedValue(o.source) + ", itself a duplicate; name the original.");
    }
    std::set<std::string> seen;
    for (std::size_t i = 0; i < d.order.size(); ++i) {
        const JsonLocation at = doc.at("/order/" + std::to_string(i));
        if (!ids.count(d.order[i])) return at.error("is " + quotedValue(d.order[i]) + "; no object has that id.");
        if (!seen.insert(d.order[i]).second) return at.error("is " + quotedValue(d.order[i]) + ", listed twice.");
    }
    for (std::size_t i = 0; i < d.fills.size(); ++i) {
        const Fill& f = d.fills[i];
        const JsonLocation at = doc.at("/fills/" + std::to_string(i));
        if (f.last && *f.last < f.frame) return at.child("last").error("is before frame (" + std::to_string(f.frame) + ").");
        if (!f.region.empty())
            if (Status s = checkPoints(f.region, at.child("region"), 3); !s) return s.error();
        if (Status s = checkLassoKeys(f.regionKeys, at.child("region_keys")); !s) return s.error();
        if (f.propagate == Propagation::Lasso && f.regionKeys.empty())
            return at.child("region_keys").error("is empty; propagation \"lasso\" follows its keys.");
        if (f.kind == FillKind::Patch)
            if (Status s = checkPair(f.offset, at.child("offset"), "an offset"); !s) return s.error();
        if (f.kind == FillKind::Anchors) {
            if (f.anchors.empty()) return at.child("anchors").error("is empty; an anchor fill needs at least one anchor.");
            for (std::size_t k = 0; k < f.anchors.size(); ++k) {
                if (Status s = checkPair(f.anchors[k].dst, at.child("anchors").child(k).child("dst"), "a point"); !s) return s.error();
                if (Status s = checkPair(f.anchors[k].src, at.child("anchors").child(k).child("src"), "a point"); !s) return s.error();
            }
        }
        if (f.valid == ValidPixels::Object && findObject(d, f.validObject) < 0)
            return at.child("valid_object").error("is " + quotedValue(f.validObject) + "; no object has that id.");
    }
    return d;
}

Status checkCoordinatesInFrame(const RetimeDocument& d, int width, int height, const JsonLocation& root) {
    const FrameBounds bounds{width, height, "frame"};
    auto keys = [&](const std::vector<LassoKey>& ks, const JsonLocation& at) -> Status {
        for (std::size_t i = 0; i < ks.size(); ++i)
            if (Status s = bounds.points(ks[i].points, at.child(i).child("points")); !s) return s;
        return {};
    };
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        const RetimeObject& o = d.objects[i];
        const JsonLocation at = root.child("objects").child(i);
        if (o.rect.size() == 4) {
            if (Status s = bounds.point(o.rect[0], o.rect[1], at.child("rect")); !s) return s;
            if (Status s = bounds.point(double(o.rect[0]) + o.rect[2], double(o.rect[1]) + o.rect[3], at.child("rect")); !s)
                return s;
        }
        for (std::size_t k = 0; k < o.scribbles.size(); ++k)
            if (Status s = bounds.points(o.scribbles[k].points, at.child("scribbles").child(k).child("points")); !s) return s;
        for (std::size_t k = 0; k < o.corrections.size(); ++k)
            if (Status s = bounds.points(o.corrections[k].stroke.points, at.child("corrections").child(k).child("stroke").child("points"));
                !s)
                return s;
        for (std::size_t k = 0; k < o.lassos.size(); ++k)
            if (Status s = keys(o.lassos[k].keys, at.child("lassos").child(k).child("keys")); !s) return s;
    }
    for (std::size_t i = 0; i < d.fills.size(); ++i) {
        const Fill& f = d.fills[i];
        const JsonLocation at = root.child("fills").child(i);
        if (Status s = bounds.points(f.region, at.child("region")); !s) return s;
        if (Status s = keys(f.regionKeys, at.child("region_keys")); !s) return s;
        if (f.offset.size() == 2)
            if (Status s = bounds.displacement(f.offset[0], f.offset[1], at.child("offset")); !s) return s;
        for (std::size_t k = 0; k < f.anchors.size(); ++k) {
            const Anchor& a = f.anchors[k];
            const JsonLocation aa = at.child("anchors").child(k);
            if (a.dst.size() == 2)
                if (Status s = bounds.point(a.dst[0], a.dst[1], aa.child("dst")); !s) return s;
            if (a.src.size() == 2)
                if (Status s = bounds.point(a.src[0], a.src[1], aa.child("src")); !s) return s;
        }
    }
    return {};
}

std::vector<int> compositingOrder(const RetimeDocument& d) {
    std::vector<int> out;
    for (const std::string& id : d.order) out.push_back(findObject(d, id));
    for (int i = 0; i < int(d.objects.size()); ++i)
        if (std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
    return out;
}

int findObject(const RetimeDocument& d, const std::string& id) {
    for (int i = 0; i < int(d.objects.size()); ++i)
        if (d.objects[i].id == id) return i;
    return -1;
}

const RetimeObject& maskOwner(const RetimeDocument& d, const RetimeObject& o) {
    if (o.source.empty()) return o;
    const int k = findObject(d, o.source);
    return k >= 0 ? d.objects[k] : o;
}

glm::vec2 evaluateShift(const std::vector<ShiftKey>& keys, double t) {
    if (keys.empty()) return {0, 0};
    if (t <= keys.front().t) return {keys.front().x, keys.front().y};
    if (t >= keys.back().t) return {keys.back().x, keys.back().y};
    for (std::size_t i = 1; i < keys.size(); ++i)
        if (t < keys[i].t) {
            const ShiftKey& a = keys[i - 1];
            const ShiftKey& b = keys[i];
            const float u = float((t - a.t) / (b.t - a.t));
            return {a.x + (b.x - a.x) * u, a.y + (b.y - a.y) * u};
        }
    return {keys.back().x, keys.back().y};
}

std::vector<glm::vec2> toVec2(const Points& p) {
    std::vector<glm::vec2> out;
    out.reserve(p.size());
    for (const auto& q : p)
        if (q.size() == 2) out.push_back({q[0], q[1]});
    return out;
}

std::vector<glm::vec2> lassoAt(const std::vector<LassoKey>& keys, double f) {
    if (keys.empty() || f < keys.front().frame || f > keys.back().frame) return {};
    if (keys.size() == 1) return toVec2(keys[0].points);
    for (std::size_t i = 1; i < keys.size(); ++i)
        if (f <= keys[i].frame) {
            const auto a = toVec2(keys[i - 1].points), b = toVec2(keys[i].points);
            const float u = float((f - keys[i - 1].frame) / double(keys[i].frame - keys[i - 1].frame));
            std::vector<glm::vec2> out(a.size());
            for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) out[k] = a[k] + (b[k] - a[k]) * u;
            return out;
        }
    return toVec2(keys.back().points);
}

}  // namespace tl::retime
