#include "retime/drag.h"

#include <cmath>

#include "retime/reconstruct/fill.h"
#include "vision/flow.h"

namespace tl::retime {

Expected<glm::vec2> objectMotion(RetimeScene& scene, int object, int f, Progress&) {
    // The motion of the mask's centroid from f to f + 1: the mean of the object's motion field.
    // (DIS flow averaged over the mask was tried first: its motion-boundary smoothing pulls the
    // object's mean towards the background's, 20 % short on the test scene.)
    auto ma = scene.masks().mask(object, f), mb = scene.masks().mask(object, f + 1);
    if (!ma) return ma.error();
    if (!mb) return mb.error();
    auto centroid = [](ConstImageView m, glm::vec2& c) {
        double sx = 0, sy = 0, n = 0;
        for (int y = 0; y < m.height(); ++y)
            for (int x = 0; x < m.width(); ++x)
                if (m.at<std::uint8_t>(x, y) >= 128) {
                    sx += x;
                    sy += y;
                    ++n;
                }
        if (n > 0) c = {float(sx / n), float(sy / n)};
        return n > 0;
    };
    glm::vec2 a, b;
    if (!centroid((*ma)->view(), a) || !centroid((*mb)->view(), b)) return glm::vec2(0, 0);
    return b - a;
}

Expected<DragResult> retimeFromDrag(RetimeScene& scene, int object, std::span<const DragSample> samples,
                                    Progress& progress, double minAlignment) {
    if (samples.empty()) return Error::badInput("retime: a drag needs at least one sample.");
    const RetimeObject& o = scene.document().objects[object];
    const double t0 = samples[0].t;
    const double tauOld = evaluateTimeMap(o.timeMap, t0);
    const int f = nearestFrame(tauOld, scene.frameCount());
    const int from = std::min(f, scene.frameCount() - 2);
    auto v = objectMotion(scene, object, std::max(0, from), progress);
    if (!v) return v.error();
    const double v2 = double(v->x) * v->x + double(v->y) * v->y;
    if (v2 < 1e-4) return Error::badInput("retime: object \"" + o.id + "\" does not move at frame " + std::to_string(f) + "; a drag cannot retime it.");
    std::vector<double> ts, ks;
    double align = 0;
    for (const DragSample& s : samples) {
        const double dv = double(s.offset.x) * v->x + double(s.offset.y) * v->y;
        const double dl = std::hypot(s.offset.x, s.offset.y);
        align += dl > 0 ? dv / (dl * std::sqrt(v2)) : 1.0;
        ts.push_back(s.t - t0);
        ks.push_back(dv / v2);
    }
    align /= samples.size();
    if (std::abs(align) < minAlignment)
        return Error::badInput("retime: the drag runs across object \"" + o.id + "\"'s motion; drag along its path to retime it.");
    double a = ks[0], b = 0;
    if (samples.size() > 1) {
        double mt = 0, mk = 0;
        for (std::size_t i = 0; i < ts.size(); ++i) { mt += ts[i]; mk += ks[i]; }
        mt /= ts.size();
        mk /= ts.size();
        double stt = 0, stk = 0;
        for (std::size_t i = 0; i < ts.size(); ++i) { stt += (ts[i] - mt) * (ts[i] - mt); stk += (ts[i] - mt) * (ks[i] - mk); }
        b = stt > 0 ? stk / stt : 0.0;
        a = mk - b * mt;
    }
    DragResult r;
    r.motion = *v;
    r.alignment = align;
    r.key = {t0, tauOld - t0 + a, objectSpeed(o, t0) + b};
    return r;
}

}  // namespace tl::retime
