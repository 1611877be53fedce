#include "shutter/coefficients.h"

#include <algorithm>
#include <cmath>

#include "core/geometry/raster.h"
#include "core/parallel.h"

namespace tl::shutter {

ShapeSet activeShapes(const ShutterDocument& d, double t, int width, int height) {
    ShapeSet s(d.shutters.size() + 1);
    for (std::size_t i = 0; i < d.shutters.size(); ++i)
        for (const auto& a : d.shutters[i].annotations)
            if (annotationActive(a, t)) s[i + 1].push_back(evaluateAnnotation(a, t, width, height));
    return s;
}

namespace {

void drawShape(ImageView mask, const AnnotationShape& a, float scale, float grow) {
    std::vector<glm::vec2> p = a.points;
    for (auto& q : p) q *= scale;
    if (a.kind == AnnotationKind::Scribble) {
        if (p.size() == 1) p.push_back(p[0] + glm::vec2(1e-3f, 0.f));
        drawStroke(mask, p, a.width * scale + 2.f * grow);
    } else {
        fillLasso(mask, p);
        if (grow > 0.f) {
            p.push_back(p[0]);
            drawStroke(mask, p, 2.f * grow);
        }
    }
}

}  // namespace

Constraints rasterizeConstraints(const ShapeSet& shapes, int w, int h, float scale) {
    const int n = static_cast<int>(shapes.size());
    Constraints out;
    out.mask = Image(w, h, 1, PixelType::U8);
    Image best(w, h, 1, PixelType::Float);  // the winning coverage
    std::vector<std::uint8_t> owner(static_cast<std::size_t>(w) * h, 0);
    Image reach(w, h, 1, PixelType::Float);
    Image cov(w, h, 1, PixelType::Float);  // one shape at a time; only its bounds are touched
    bool infinite = false;
    for (int i = 1; i < n; ++i) {
        for (const auto& a : shapes[static_cast<std::size_t>(i)]) {
            out.any = true;
            std::vector<glm::vec2> p = a.points;
            for (auto& q : p) q *= scale;
            if (p.size() == 1) p.push_back(p[0] + glm::vec2(1e-3f, 0.f));
            PixelRect r = a.kind == AnnotationKind::Scribble ? strokeBounds(p, a.width * scale + 2.f, w, h) : lassoBounds(p, w, h);
            drawShape(cov, a, scale, 0.f);
            for (int y = r.y0; y < r.y1; ++y)
                for (int x = r.x0; x < r.x1; ++x) {
                    float& c = cov.at<float>(x, y);
                    if (c >= 0.5f && c > best.at<float>(x, y)) {
                        best.at<float>(x, y) = c;
                        owner[static_cast<std::size_t>(y) * w + x] = static_cast<std::uint8_t>(std::min(i, 255));
                    }
                    c = 0.f;
                }
            if (a.radiusPx < 0) infinite = true;
            else drawShape(reach, a, scale, static_cast<float>(a.radiusPx) * scale);
        }
    }
    // Shutters 1 … n − 1 in groups of four; the default's constraints are the mask's pixels
    // where none of them is 1.
    const int groups = (n - 1 + 3) / 4;
    for (int g = 0; g < groups; ++g) out.values.emplace_back(w, h, std::min(4, n - 1 - 4 * g), PixelType::Float);
    parallelFor(h, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
        for (int x = 0; x < w; ++x) {
            int o = owner[static_cast<std::size_t>(y) * w + x];
            bool constrained = o > 0;
            if (!constrained && !infinite && reach.at<float>(x, y) < 0.5f) constrained = true;  // default, o = 0
            if (!constrained) continue;
            out.mask.at<std::uint8_t>(x, y) = 255;
            if (o > 0) out.values[static_cast<std::size_t>((o - 1) / 4)].at<float>(x, y, (o - 1) % 4) = 1.f;
        }
    });
    return out;
}

Expected<temporal::CoefficientMap> computeCoefficients(const ShapeSet& shapes, int width, int height, bool aggregate,
                                                       const solvers::DiffusionParams& params, Progress& progress) {
    const int n = static_cast<int>(shapes.size());
    const int w = aggregate ? (width + 1) / 2 : width, h = aggregate ? (height + 1) / 2 : height;
    bool any = false;
    for (int i = 1; i < n; ++i) any |= !shapes[static_cast<std::size_t>(i)].empty();
    if (!any) return temporal::CoefficientMap::uniform(w, h, n, 0);
    Constraints c = rasterizeConstraints(shapes, w, h, aggregate ? 0.5f : 1.f);
    temporal::CoefficientMap m{w, h, n, std::vector<float>(static_cast<std::size_t>(w) * h * n, 0.f)};
    // Every constraint is one-hot, so the constraints of the n shutters sum to 1 and (the
    // equation being linear) so do their solutions: only shutters 1 … n − 1 are solved, in groups
    // of four, and the default's coefficient is 1 minus their sum (a third less work for three
    // shutters, one solve instead of two for five). Exact on the constraints; elsewhere within
    // the solve's own accuracy.
    for (std::size_t g = 0; g < c.values.size(); ++g) {
        const int first = 1 + 4 * static_cast<int>(g);
        const Image& values = c.values[g];
        const int ch = values.channels();
        auto field = solvers::diffuse(c.mask, values, params, progress);
        if (!field) return field.error();
        parallelFor(h, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < w; ++x)
                    for (int k = 0; k < ch; ++k) m.at(x, y)[first + k] = field->at<float>(x, y, k);
        });
    }
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                float* p = m.at(x, y);
                float rest = 1.f;
                for (int i = 1; i < n; ++i) rest -= p[i];
                p[0] = rest;
                float s = 0.f;
                for (int i = 0; i < n; ++i) s += (p[i] = std::max(p[i], 0.f));
                if (s > 0.f) for (int i = 0; i < n; ++i) p[i] /= s;
                else { std::fill(p, p + n, 0.f); p[0] = 1.f; }
            }
    });
    return m;
}

Expected<const temporal::CoefficientMap*> CoefficientCache::get(const ShapeSet& shapes, int width, int height, bool aggregate,
                                                               const solvers::DiffusionParams& params, Progress& progress) {
    if (m_w == width && m_h == height && m_agg == aggregate && writeFields(m_params) == writeFields(params) && m_shapes == shapes) return &m_map;
    auto m = computeCoefficients(shapes, width, height, aggregate, params, progress);
    if (!m) return m.error();
    m_map = std::move(*m);
    m_shapes = shapes;
    m_w = width;
    m_h = height;
    m_agg = aggregate;
    m_params = params;
    ++m_solves;
    return &m_map;
}

}  // namespace tl::shutter
