#include "lightpaint/coverage.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <opencv2/imgproc.hpp>

#include "core/cache/disk_cache.h"
#include "lightpaint/render.h"
#include "lightpaint/strokes.h"

namespace tl::lightpaint {

bool CaptureCoverage::inside(glm::vec2 p) const {
    if (hull.size() < 3) return false;
    // Inside a convex polygon: on the same side of every edge as its interior.
    double area = 0;
    for (std::size_t i = 0; i < hull.size(); ++i) {
        const glm::vec2 a = hull[i], b = hull[(i + 1) % hull.size()];
        area += double(a.x) * b.y - double(b.x) * a.y;
    }
    const double orientation = area >= 0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < hull.size(); ++i) {
        const glm::vec2 a = hull[i], b = hull[(i + 1) % hull.size()];
        const double cross = double(b.x - a.x) * (p.y - a.y) - double(b.y - a.y) * (p.x - a.x);
        if (orientation * cross < -1e-3) return false;
    }
    return true;
}

CaptureCoverage captureCoverage(const CaptureBundle& bundle) {
    CaptureCoverage c;
    std::vector<cv::Point2f> points;
    for (const CapturedLight& l : bundle.lights()) {
        c.positions.push_back(l.position);
        c.person.push_back(l.person);
        points.emplace_back(l.position.x, l.position.y);
    }
    if (points.size() >= 3) {
        std::vector<cv::Point2f> hull;
        cv::convexHull(points, hull);
        if (hull.size() >= 3)
            for (const cv::Point2f& q : hull) c.hull.emplace_back(q.x, q.y);
    }
    return c;
}

std::vector<std::vector<glm::vec2>> runsOutside(const CaptureCoverage& coverage, const Stroke& stroke) {
    std::vector<std::vector<glm::vec2>> runs;
    const Polyline path = strokePath(stroke);
    bool open = false;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
        const glm::vec2 a = path[i], b = path[i + 1];
        const int steps = std::max(1, static_cast<int>(std::ceil(glm::distance(a, b) / 2.0f)));
        for (int k = i == 0 ? 0 : 1; k <= steps; ++k) {
            const glm::vec2 q = a + (b - a) * (static_cast<float>(k) / static_cast<float>(steps));
            if (coverage.inside(q)) {
                open = false;
                continue;
            }
            if (!open) runs.emplace_back();
            runs.back().push_back(q);
            open = true;
        }
    }
    return runs;
}

std::optional<std::shared_ptr<CaptureBundle>> preparedCapture(const LoadedDocument& doc) {
    auto d = readLightpaintDocument(doc);
    if (!d) return std::nullopt;
    if (d->capture.bundle) {
        auto b = CaptureBundle::open(doc.resolve(*d->capture.bundle));
        if (b) return *b;
        return std::nullopt;
    }
    auto entry = findCacheEntry(documentCacheFolder(doc), kCaptureCacheKind, captureCacheKey(doc, *d));
    if (!entry) return std::nullopt;
    auto b = CaptureBundle::open(*entry);
    if (!b) return std::nullopt;
    return *b;
}

}  // namespace tl::lightpaint
