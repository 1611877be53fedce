#include "core/geometry/spline.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace tl {

namespace {

constexpr float kAlpha = 0.5f;  // centripetal
constexpr int kMinDepth = 2;    // every span is cut in at least 4 before the flatness test
constexpr int kMaxDepth = 16;

struct Span4 {
    glm::vec2 p0, p1, p2, p3;
};

Span4 spanPoints(std::span<const glm::vec2> c, bool closed, int k) {
    int n = static_cast<int>(c.size());
    auto at = [&](int i) -> glm::vec2 {
        if (closed) return c[static_cast<std::size_t>(((i % n) + n) % n)];
        if (i < 0) return 2.0f * c[0] - c[1];
        if (i >= n) return 2.0f * c[static_cast<std::size_t>(n - 1)] - c[static_cast<std::size_t>(n - 2)];
        return c[static_cast<std::size_t>(i)];
    };
    return {at(k - 1), at(k), at(k + 1), at(k + 2)};
}

glm::vec2 evalSpan(const Span4& s, float u) {
    auto knot = [](glm::vec2 a, glm::vec2 b) {
        return std::max(std::pow(glm::distance(a, b), kAlpha), 1e-6f);
    };
    float t0 = 0.0f;
    float t1 = t0 + knot(s.p0, s.p1);
    float t2 = t1 + knot(s.p1, s.p2);
    float t3 = t2 + knot(s.p2, s.p3);
    if (u <= 0.0f) return s.p1;
    if (u >= 1.0f) return s.p2;
    float t = t1 + (t2 - t1) * u;
    glm::vec2 a1 = ((t1 - t) * s.p0 + (t - t0) * s.p1) / (t1 - t0);
    glm::vec2 a2 = ((t2 - t) * s.p1 + (t - t1) * s.p2) / (t2 - t1);
    glm::vec2 a3 = ((t3 - t) * s.p2 + (t - t2) * s.p3) / (t3 - t2);
    glm::vec2 b1 = ((t2 - t) * a1 + (t - t0) * a2) / (t2 - t0);
    glm::vec2 b2 = ((t3 - t) * a2 + (t - t1) * a3) / (t3 - t1);
    return ((t2 - t) * b1 + (t - t1) * b2) / (t2 - t1);
}

float distToChord(glm::vec2 q, glm::vec2 a, glm::vec2 b) { return distanceToSegment(q, a, b); }

// Appends the points of (u0, u1] of the span, subdividing until flat within tol: the midpoint
// and the quarter points must lie within tol of the chord.
void flatten(const Span4& s, float u0, glm::vec2 q0, float u1, glm::vec2 q1, float tol, int depth,
             Polyline& out) {
    float um = 0.5f * (u0 + u1);
    glm::vec2 qm = evalSpan(s, um);
    bool flat = depth >= kMinDepth && distToChord(qm, q0, q1) <= tol &&
                distToChord(evalSpan(s, 0.5f * (u0 + um)), q0, q1) <= tol &&
                distToChord(evalSpan(s, 0.5f * (um + u1)), q0, q1) <= tol;
    if (flat || depth >= kMaxDepth) {
        out.push_back(q1);
        return;
    }
    flatten(s, u0, q0, um, qm, tol, depth + 1, out);
    flatten(s, um, qm, u1, q1, tol, depth + 1, out);
}

}  // namespace

int catmullRomSpanCount(int pointCount, bool closed) {
    if (pointCount < 2) return 0;
    if (closed && pointCount >= 3) return pointCount;
    return pointCount - 1;
}

glm::vec2 catmullRomPoint(std::span<const glm::vec2> ctrl, bool closed, int k, float u) {
    return evalSpan(spanPoints(ctrl, closed && ctrl.size() >= 3, k), u);
}

Polyline sampleCatmullRom(std::span<const glm::vec2> input, const SplineSampling& s) {
    Polyline c = removeDuplicates(input);
    bool closed = s.closed;
    if (closed && c.size() > 1 && glm::distance(c.front(), c.back()) < 1e-6f) c.pop_back();
    if (c.size() < 3) closed = false;
    if (c.size() < 2) return c;
    int spans = catmullRomSpanCount(static_cast<int>(c.size()), closed);
    float tol = std::max(s.maxDeviationPx, 1e-4f);
    Polyline out{c[0]};
    for (int k = 0; k < spans; ++k) {
        Span4 sp = spanPoints(c, closed, k);
        if (s.stepPx > 0.0f) {
            Polyline fine{sp.p1};
            flatten(sp, 0.0f, sp.p1, 1.0f, sp.p2, std::min(tol, 0.01f), 0, fine);
            float len = polylineLength(fine);
            int pieces = std::max(1, static_cast<int>(std::ceil(len / s.stepPx - 1e-4f)));
            Polyline even = resampleCount(fine, pieces + 1);
            out.insert(out.end(), even.begin() + 1, even.end());
        } else {
            flatten(sp, 0.0f, sp.p1, 1.0f, sp.p2, tol, 0, out);
        }
        out.back() = sp.p2;  // exactly the control point
    }
    return out;
}

Polyline sampleCatmullRomAt(std::span<const glm::vec2> input, std::span<const int> curved, const SplineSampling& s) {
    // Merge consecutive duplicates as sampleCatmullRom does, carrying each point's flag along.
    Polyline c;
    std::vector<char> smooth;
    for (std::size_t i = 0; i < input.size(); ++i) {
        const bool flag = std::find(curved.begin(), curved.end(), int(i)) != curved.end();
        if (!c.empty() && glm::distance(c.back(), input[i]) < 1e-6f) {
            smooth.back() = smooth.back() || flag;
            continue;
        }
        c.push_back(input[i]);
        smooth.push_back(flag);
    }
    if (c.size() < 3) return c;  // one segment at most: nothing to bend
    const float tol = std::max(s.maxDeviationPx, 1e-4f);
    Polyline out{c[0]};
    for (int k = 0; k + 1 < static_cast<int>(c.size()); ++k) {
        if (smooth[std::size_t(k)] || smooth[std::size_t(k) + 1]) {
            const Span4 sp = spanPoints(c, false, k);
            flatten(sp, 0.0f, sp.p1, 1.0f, sp.p2, tol, 0, out);  // ends on sp.p2, the next control point
        } else {
            out.push_back(c[std::size_t(k) + 1]);
        }
    }
    return out;
}

}  // namespace tl
