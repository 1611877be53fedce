#include "core/geometry/polyline.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace tl {

namespace {

double segLength(glm::vec2 a, glm::vec2 b) {
    double dx = double(b.x) - a.x, dy = double(b.y) - a.y;
    return std::sqrt(dx * dx + dy * dy);
}

// Index k of the segment [k, k+1] containing arc length s, and the fraction inside it.
struct Locate {
    std::size_t k = 0;
    float f = 0.0f;
};

Locate locate(std::span<const glm::vec2> p, const std::vector<double>& cum, double s) {
    std::size_t n = p.size();
    if (s <= 0.0) return {0, 0.0f};
    if (s >= cum.back()) return {n - 2, 1.0f};
    // First point with cum > s; the segment ends there.
    auto it = std::upper_bound(cum.begin(), cum.end(), s);
    std::size_t k = static_cast<std::size_t>(it - cum.begin()) - 1;
    k = std::min(k, n - 2);
    double len = cum[k + 1] - cum[k];
    float f = len > 0.0 ? static_cast<float>((s - cum[k]) / len) : 0.0f;
    return {k, f};
}

std::vector<double> cumulative(std::span<const glm::vec2> p) {
    std::vector<double> cum(p.size(), 0.0);
    for (std::size_t k = 1; k < p.size(); ++k) cum[k] = cum[k - 1] + segLength(p[k - 1], p[k]);
    return cum;
}

}  // namespace

float polylineLength(std::span<const glm::vec2> p) {
    double total = 0.0;
    for (std::size_t k = 1; k < p.size(); ++k) total += segLength(p[k - 1], p[k]);
    return static_cast<float>(total);
}

std::vector<float> cumulativeLengths(std::span<const glm::vec2> p) {
    std::vector<double> cum = cumulative(p);
    return std::vector<float>(cum.begin(), cum.end());
}

glm::vec2 pointAtLength(std::span<const glm::vec2> p, float s) {
    if (p.empty()) return {};
    if (p.size() == 1) return p[0];
    std::vector<double> cum = cumulative(p);
    Locate l = locate(p, cum, s);
    return p[l.k] + (p[l.k + 1] - p[l.k]) * l.f;
}

glm::vec2 tangentAtLength(std::span<const glm::vec2> p, float s) {
    Polyline q = removeDuplicates(p);
    if (q.size() < 2) return {};
    std::vector<double> cum = cumulative(q);
    Locate l = locate(q, cum, s);
    return glm::normalize(q[l.k + 1] - q[l.k]);
}

Polyline resampleByLength(std::span<const glm::vec2> p, float step) {
    if (p.size() < 2 || !(step > 0.0f)) return Polyline(p.begin(), p.end());
    std::vector<double> cum = cumulative(p);
    double total = cum.back();
    if (total <= 0.0) return Polyline(p.begin(), p.end());
    // Intervals of `step`, the last one in (0, step]: the tiny remainder of a floating-point
    // division must not create a point a hair before the end.
    auto count = static_cast<std::size_t>(std::ceil(total / step - 1e-6));
    Polyline out;
    out.reserve(count + 1);
    std::size_t k = 0;
    for (std::size_t i = 0; i < count; ++i) {
        double s = double(step) * double(i);
        while (k + 2 < p.size() && cum[k + 1] <= s) ++k;
        double len = cum[k + 1] - cum[k];
        float f = len > 0.0 ? static_cast<float>((s - cum[k]) / len) : 0.0f;
        out.push_back(p[k] + (p[k + 1] - p[k]) * f);
    }
    out.push_back(p.back());
    return out;
}

Polyline subPolyline(std::span<const glm::vec2> p, float s0, float s1) {
    Polyline out{pointAtLength(p, s0)};
    std::vector<float> cum = cumulativeLengths(p);
    for (std::size_t i = 0; i < p.size(); ++i)
        if (cum[i] > s0 && cum[i] < s1) out.push_back(p[i]);
    out.push_back(pointAtLength(p, s1));
    return out;
}

Polyline resampleCount(std::span<const glm::vec2> p, int count) {
    if (count <= 0 || p.empty()) return {};
    if (count == 1 || p.size() == 1) return Polyline(static_cast<std::size_t>(count), p[0]);
    std::vector<double> cum = cumulative(p);
    double total = cum.back();
    Polyline out;
    out.reserve(static_cast<std::size_t>(count));
    std::size_t k = 0;
    for (int i = 0; i < count - 1; ++i) {
        double s = total * i / (count - 1);
        while (k + 2 < p.size() && cum[k + 1] <= s) ++k;
        double len = cum[k + 1] - cum[k];
        float f = len > 0.0 ? static_cast<float>((s - cum[k]) / len) : 0.0f;
        out.push_back(p[k] + (p[k + 1] - p[k]) * f);
    }
    out.push_back(p.back());
    return out;
}

Polyline removeDuplicates(std::span<const glm::vec2> p, float epsilon) {
    Polyline out;
    out.reserve(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
        if (!out.empty() && glm::distance(out.back(), p[k]) < epsilon) {
            if (k + 1 == p.size() && out.size() > 1) out.back() = p[k];
            continue;
        }
        out.push_back(p[k]);
    }
    return out;
}

float distanceToSegment(glm::vec2 q, glm::vec2 a, glm::vec2 b) {
    glm::vec2 d = b - a;
    float dd = glm::dot(d, d);
    float t = dd > 0.0f ? std::clamp(glm::dot(q - a, d) / dd, 0.0f, 1.0f) : 0.0f;
    return glm::length(q - (a + d * t));
}

float distanceToPolyline(glm::vec2 q, std::span<const glm::vec2> p) {
    if (p.empty()) return std::numeric_limits<float>::infinity();
    if (p.size() == 1) return glm::length(q - p[0]);
    float best = std::numeric_limits<float>::infinity();
    for (std::size_t k = 1; k < p.size(); ++k) best = std::min(best, distanceToSegment(q, p[k - 1], p[k]));
    return best;
}

}  // namespace tl
