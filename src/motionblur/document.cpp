#include "motionblur/document.h"

#include <cmath>
#include <set>
#include <sstream>

#include "core/document/frame_bounds.h"

namespace tl::motionblur {

std::vector<glm::vec2> toPoints(const std::vector<std::vector<float>>& list) {
    std::vector<glm::vec2> out;
    out.reserve(list.size());
    for (const auto& p : list) out.push_back({p[0], p[1]});
    return out;
}

namespace {

Status checkPoint(const std::vector<float>& p, const JsonLocation& at) {
    if (p.empty()) return at.error("is missing or empty; a point [x, y] is required.");
    if (p.size() != 2) return at.error("has " + std::to_string(p.size()) + " values; a point is [x, y].");
    return {};
}

Status checkPoints(const std::vector<std::vector<float>>& list, const JsonLocation& at) {
    for (std::size_t i = 0; i < list.size(); ++i)
        if (Status s = checkPoint(list[i], at.child(i)); !s) return s;
    return {};
}

Status checkRect(const std::vector<float>& r, const JsonLocation& at) {
    if (r.empty()) return at.error("is missing or empty; a rectangle [x0, y0, x1, y1] is required.");
    if (r.size() != 4) return at.error("has " + std::to_string(r.size()) + " values; a rectangle is [x0, y0, x1, y1].");
    if (!(r[2] > r[0] && r[3] > r[1])) return at.error("is empty; a rectangle is [x0, y0, x1, y1] with x1 > x0 and y1 > y0.");
    return {};
}

Status checkMotion(const Motion& m, const JsonLocation& at) {
    switch (m.type) {
        case MotionType::None: break;
        case MotionType::Vector:
            if (m.vector.empty()) return at.error("is a \"vector\" motion without a \"vector\" [dx, dy].");
            if (Status s = checkPoint(m.vector, at.child("vector")); !s) return s;
            break;
        case MotionType::Path:
            if (m.path.size() < 2)
                return at.child("path").error("has " + std::to_string(m.path.size()) +
                                              " points; a path motion needs 2 or more.");
            if (Status s = checkPoints(m.path, at.child("path")); !s) return s;
            break;
        case MotionType::Field:
            if (m.segments.empty()) return at.error("is a \"field\" motion without annotation \"segments\".");
            for (std::size_t i = 0; i < m.segments.size(); ++i) {
                JsonLocation si = at.child("segments").child(i);
                const FieldSegment& s = m.segments[i];
                if (Status e = checkPoint(s.from, si.child("from")); !e) return e;
                if (Status e = checkPoint(s.to, si.child("to")); !e) return e;
                if (Status e = checkPoints(s.brush, si.child("brush")); !e) return e;
            }
            break;
    }
    return {};
}

}  // namespace

Status checkCoordinatesInPhoto(const MotionBlurDocument& d, int width, int height, const JsonLocation& root) {
    const FrameBounds bounds{width, height, "photo"};
    auto point = [&](const std::vector<float>& p, const JsonLocation& at) -> Status {
        return p.size() < 2 ? Status{} : bounds.point(p[0], p[1], at);
    };
    auto rect = [&](const std::vector<float>& r, const JsonLocation& at) -> Status {
        if (r.size() != 4) return {};
        if (Status s = bounds.point(r[0], r[1], at); !s) return s;
        return bounds.point(r[2], r[3], at);
    };
    auto motion = [&](const Motion& m, const JsonLocation& at) -> Status {
        if (m.vector.size() == 2)
            if (Status s = bounds.displacement(m.vector[0], m.vector[1], at.child("vector")); !s) return s;
        if (Status s = bounds.points(m.path, at.child("path")); !s) return s;
        for (std::size_t i = 0; i < m.segments.size(); ++i) {
            const JsonLocation seg = at.child("segments").child(i);
            if (Status s = point(m.segments[i].from, seg.child("from")); !s) return s;
            if (Status s = point(m.segments[i].to, seg.child("to")); !s) return s;
            if (Status s = bounds.points(m.segments[i].brush, seg.child("brush")); !s) return s;
        }
        return {};
    };
    if (Status s = rect(d.rect, root.child("rect")); !s) return s;
    for (std::size_t i = 0; i < d.scribbles.size(); ++i)
        if (Status s = bounds.points(d.scribbles[i].points, root.child("scribbles").child(i).child("points")); !s) return s;
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        const JsonLocation at = root.child("objects").child(i);
        if (Status s = point(d.objects[i].at, at.child("at")); !s) return s;
        if (Status s = motion(d.objects[i].motion, at.child("motion")); !s) return s;
    }
    if (Status s = motion(d.background.motion, root.child("background").child("motion")); !s) return s;
    for (std::size_t i = 0; i < d.hdr.size(); ++i)
        if (Status s = rect(d.hdr[i].rect, root.child("hdr").child(i).child("rect")); !s) return s;
    if (d.mirror) {
        if (Status s = point(d.mirror->from, root.child("mirror").child("from")); !s) return s;
        if (Status s = point(d.mirror->to, root.child("mirror").child("to")); !s) return s;
    }
    return {};
}

Expected<MotionBlurDocument> readMotionBlurDocument(const LoadedDocument& doc) {
    MotionBlurDocument d;
    if (Status s = readFields(doc.root, d, doc.at()); !s) return s.error();
    JsonLocation root = doc.at();
    if (!d.rect.empty())
        if (Status s = checkRect(d.rect, root.child("rect")); !s) return s.error();
    for (std::size_t i = 0; i < d.scribbles.size(); ++i) {
        JsonLocation at = root.child("scribbles").child(i);
        if (d.scribbles[i].points.size() < 2)
            return at.child("points").error("has " + std::to_string(d.scribbles[i].points.size()) +
                                            " points; a scribble needs 2 or more.");
        if (Status s = checkPoints(d.scribbles[i].points, at.child("points")); !s) return s.error();
    }
    std::set<int> maskLayers;
    for (std::size_t i = 0; i < d.masks.size(); ++i)
        if (!maskLayers.insert(d.masks[i].layer).second)
            return root.child("masks").child(i).child("layer").error("is " + std::to_string(d.masks[i].layer) +
                                                                      ", which another mask already defines.");
    std::set<std::string> ids;
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        const ObjectSpec& o = d.objects[i];
        JsonLocation at = root.child("objects").child(i);
        if (o.id.empty() || o.id == "background")
            return at.child("id").error("is " + quotedValue(o.id) + "; an object id must be a non-empty name other than \"background\".");
        if (!ids.insert(o.id).second) return at.child("id").error("is " + quotedValue(o.id) + ", which another object already uses.");
        if (!o.at.empty())
            if (Status s = checkPoint(o.at, at.child("at")); !s) return s.error();
        if (Status s = checkMotion(o.motion, at.child("motion")); !s) return s.error();
    }
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        const ObjectSpec& o = d.objects[i];
        JsonLocation at = root.child("objects").child(i).child("mirror_of");
        if (o.mirrorOf.empty()) continue;
        if (!ids.count(o.mirrorOf) || o.mirrorOf == o.id)
            return at.error("is " + quotedValue(o.mirrorOf) + ", which names no other object.");
        if (!d.mirror) return at.error("needs a \"mirror\" axis in the document.");
    }
    if (Status s = checkMotion(d.background.motion, root.child("background").child("motion")); !s) return s.error();
    std::set<std::string> ordered;
    for (std::size_t i = 0; i < d.order.size(); ++i) {
        JsonLocation at = root.child("order").child(i);
        if (!ids.count(d.order[i])) return at.error("is " + quotedValue(d.order[i]) + ", which names no object.");
        if (!ordered.insert(d.order[i]).second) return at.error("is " + quotedValue(d.order[i]) + ", which is listed twice.");
    }
    if (!d.order.empty() && ordered.size() != ids.size())
        return root.child("order").error("lists " + std::to_string(ordered.size()) + " of the " +
                                         std::to_string(ids.size()) + " objects; it must list every object once.");
    if (!d.follow.empty() && !ids.count(d.follow))
        return root.child("follow").error("is " + quotedValue(d.follow) + ", which names no object.");
    for (std::size_t i = 0; i < d.hdr.size(); ++i)
        if (Status s = checkRect(d.hdr[i].rect, root.child("hdr").child(i).child("rect")); !s) return s.error();
    if (d.mirror) {
        if (Status s = checkPoint(d.mirror->from, root.child("mirror").child("from")); !s) return s.error();
        if (Status s = checkPoint(d.mirror->to, root.child("mirror").child("to")); !s) return s.error();
        if (d.mirror->from == d.mirror->to) return root.child("mirror").error("has two equal points; an axis needs two.");
    }
    if (!d.objects.empty() && d.rect.empty() && d.masks.empty() && d.scribbles.empty())
        return root.child("objects").error("name objects, but nothing defines the layers: give a \"rect\", \"scribbles\" or \"masks\".");
    return d;
}

}  // namespace tl::motionblur
