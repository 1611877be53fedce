#include "lightpaint/strokes.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <opencv2/imgproc.hpp>

#include "core/color/transfer.h"
#include "core/geometry/raster.h"
#include "core/geometry/spline.h"
#include "core/io/image_io.h"
#include "core/io/svg.h"

namespace tl::lightpaint {

Polyline strokePath(const Stroke& s, std::vector<float>* ctrlLen) {
    Polyline ctrl;
    for (const ControlPoint& p : s.points) ctrl.push_back({p.x, p.y});
    Polyline path;
    if (s.kind == StrokeKind::Spline && ctrl.size() >= 2) {
        Polyline dedup = removeDuplicates(ctrl);
        SplineSampling ss;
        ss.maxDeviationPx = 0.05f;
        path = sampleCatmullRom(dedup, ss);
    } else {
        path = ctrl;
    }
    if (ctrlLen) {
        // Control points are vertices of the path, in order: find each one's arc length.
        std::vector<float> cum = cumulativeLengths(path);
        ctrlLen->clear();
        std::size_t j = 0;
        for (const glm::vec2& c : ctrl) {
            while (j + 1 < path.size() && glm::length(path[j] - c) > 1e-3f) ++j;
            ctrlLen->push_back(path.empty() ? 0.0f : cum[std::min(j, cum.size() - 1)]);
        }
    }
    return path;
}

namespace {

struct Props {
    glm::vec3 color;
    float intensity, thickness, depth;
    double t;
};

Props propsAt(const Stroke& s, const std::vector<float>& len, float at) {
    auto get = [&](std::size_t i) {
        const ControlPoint& p = s.points[i];
        return Props{{p.color[0], p.color[1], p.color[2]}, p.intensity, p.thickness, p.depth.value_or(0.0f),
                     p.t.value_or(0.0)};
    };
    if (s.points.size() == 1 || at <= len.front()) return get(0);
    for (std::size_t i = 0; i + 1 < len.size(); ++i) {
        if (at <= len[i + 1]) {
            const float span = len[i + 1] - len[i];
            const float u = span > 0 ? (at - len[i]) / span : 0.0f;
            Props a = get(i), b = get(i + 1);
            return Props{a.color + (b.color - a.color) * u, a.intensity + (b.intensity - a.intensity) * u,
                         a.thickness + (b.thickness - a.thickness) * u, a.depth + (b.depth - a.depth) * u,
                         a.t + (b.t - a.t) * u};
        }
    }
    return get(s.points.size() - 1);
}

LightSample sampleAt(const Stroke& s, const Polyline& path, const std::vector<float>& len, float at, float weight) {
    Props p = propsAt(s, len, at);
    LightSample out;
    out.position = pointAtLength(path, at);
    out.emission = p.color * (p.intensity * weight);
    out.color = p.color;
    out.thickness = p.thickness;
    out.depth = p.depth;
    out.trail = s.trail;
    return out;
}

}  // namespace

std::vector<LightSample> sampleStroke(const Stroke& s) {
    std::vector<float> len;
    Polyline path = strokePath(s, &len);
    std::vector<LightSample> out;
    if (path.empty()) return out;
    const float total = polylineLength(path);
    std::vector<float> at;
    if (total <= 0.0f) at.push_back(0.0f);
    else
        for (float a = 0.0f; a <= total + 1e-4f; a += s.spacingPx) at.push_back(std::min(a, total));
    for (std::size_t i = 0; i < at.size(); ++i) {
        float weight = 1.0f;
        if (s.speedSensitive) {
            const float a0 = i == 0 ? at[i] : 0.5f * (at[i - 1] + at[i]);
            const float a1 = i + 1 == at.size() ? at[i] : 0.5f * (at[i] + at[i + 1]);
            const double dwell = propsAt(s, len, a1).t - propsAt(s, len, a0).t;
            weight = static_cast<float>(std::max(0.0, dwell) * s.speedFps);
        }
        out.push_back(sampleAt(s, path, len, at[i], weight));
    }
    return out;
}

std::vector<LightSample> sampleStrokeRange(const Stroke& s, float u0, float u1, int count) {
    std::vector<float> len;
    Polyline path = strokePath(s, &len);
    std::vector<LightSample> out;
    if (path.empty() || count <= 0) return out;
    const float total = polylineLength(path);
    for (int k = 0; k < count; ++k) {
        const float u = u0 + (u1 - u0) * (k + 0.5f) / count;
        out.push_back(sampleAt(s, path, len, std::clamp(u, 0.0f, 1.0f) * total, 1.0f / count));
    }
    return out;
}

void drawTrail(std::span<const LightSample> samples, ImageView rgb) {
    const int w = rgb.width(), h = rgb.height();
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const LightSample& a = samples[i];
        const LightSample& b = i + 1 < samples.size() ? samples[i + 1] : samples[i];
        const float width = 0.5f * (a.thickness + b.thickness);
        if (width <= 0.0f || a.trail <= 0.0f) continue;
        glm::vec2 seg[2] = {a.position, b.position};
        const int n = a.position == b.position ? 1 : 2;
        if (n == 1 && samples.size() > 1) continue;  // the last sample's segment is the previous one
        PixelRect box = strokeBounds(std::span<const glm::vec2>(seg, 2), width, w, h);
        if (box.empty()) continue;
        Image m(box.width(), box.height(), 1, PixelType::Float);
        glm::vec2 local[2] = {seg[0] - glm::vec2(box.x0, box.y0), seg[1] - glm::vec2(box.x0, box.y0)};
        drawStroke(m.view(), std::span<const glm::vec2>(local, 2), width);
        // A single point: a disc, drawn as a zero-length segment's caps.
        const glm::vec3 e = 0.5f * (a.color + b.color) * a.trail;
        for (int y = 0; y < box.height(); ++y) {
            const float* mm = m.row<float>(y);
            float* d = rgb.row<float>(box.y0 + y) + 3 * box.x0;
            for (int x = 0; x < box.width(); ++x) {
                if (mm[x] <= 0.0f) continue;
                d[3 * x] = std::max(d[3 * x], e.x * mm[x]);
                d[3 * x + 1] = std::max(d[3 * x + 1], e.y * mm[x]);
                d[3 * x + 2] = std::max(d[3 * x + 2], e.z * mm[x]);
            }
        }
    }
}

Expected<std::vector<LightSample>> sampleDrawing(const Drawing& d, const std::string& path, int width, int height,
                                                 ImageView trail) {
    float rx = 0, ry = 0, rw = static_cast<float>(width), rh = static_cast<float>(height);
    if (d.rect.size() == 4) { rx = d.rect[0]; ry = d.rect[1]; rw = d.rect[2]; rh = d.rect[3]; }
    const int iw = std::max(1, static_cast<int>(std::lround(rw))), ih = std::max(1, static_cast<int>(std::lround(rh)));
    Image rgba;  // float RGBA, linear colour, straight alpha
    std::string ext = path.size() > 4 ? path.substr(path.size() - 4) : "";
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".svg") {
        auto r = rasterizeSvg(path, iw, ih);
        if (!r) return r.error();
        rgba = std::move(*r);
        for (int y = 0; y < ih; ++y)
            for (int x = 0; x < iw; ++x)
                for (int c = 0; c < 3; ++c) rgba.row<float>(y)[4 * x + c] = srgbToLinear(rgba.row<float>(y)[4 * x + c]);
    } else {
        auto r = readImage(path);
        if (!r) return r.error();
        Image lin = toLinearFloat(r->view(), defaultColorSpaceForPath(path));
        cv::Mat m = toMat(lin.view()), resized;
        cv::resize(m, resized, cv::Size(iw, ih), 0, 0, cv::INTER_AREA);
        rgba = Image(iw, ih, 4, PixelType::Float);
        const int c = lin.channels();
        for (int y = 0; y < ih; ++y)
            for (int x = 0; x < iw; ++x) {
                const float* s = resized.ptr<float>(y) + c * x;
                float* o = rgba.row<float>(y) + 4 * x;
                o[0] = s[0];
                o[1] = c >= 3 ? s[1] : s[0];
                o[2] = c >= 3 ? s[2] : s[0];
                o[3] = (c == 2 || c == 4) ? s[c - 1] : 1.0f;
            }
    }
    const glm::vec3 tint{d.color[0], d.color[1], d.color[2]};
    std::vector<LightSample> out;
    const int step = std::max(1, static_cast<int>(std::lround(d.stepPx)));
    for (int y = 0; y < ih; ++y)
        for (int x = 0; x < iw; ++x) {
            const float* p = rgba.row<float>(y) + 4 * x;
            const glm::vec3 c{p[0] * p[3], p[1] * p[3], p[2] * p[3]};
            const float v = std::max(c.x, std::max(c.y, c.z));
            const int fx = static_cast<int>(std::floor(rx)) + x, fy = static_cast<int>(std::floor(ry)) + y;
            if (fx >= 0 && fy >= 0 && fx < width && fy < height && d.trail > 0.0f) {
                float* t = trail.row<float>(fy) + 3 * fx;
                for (int k = 0; k < 3; ++k) t[k] = std::max(t[k], c[k] * tint[k] * d.trail);
            }
            if (x % step || y % step || v <= d.threshold) continue;
            LightSample s;
            s.position = {rx + x + 0.5f, ry + y + 0.5f};
            if (s.position.x < 0 || s.position.y < 0 || s.position.x >= width || s.position.y >= height) continue;
            s.emission = c * tint * (d.intensity * static_cast<float>(step * step));
            out.push_back(s);
        }
    return out;
}

}  // namespace tl::lightpaint
