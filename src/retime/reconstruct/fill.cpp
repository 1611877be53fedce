#include "retime/reconstruct/fill.h"

#include <cmath>

#include "core/geometry/raster.h"
#include "core/parallel.h"
#include "solvers/diffusion.h"
#include "solvers/poisson.h"
#include "vision/background_motion.h"
#include "vision/flow_cache.h"

namespace tl::retime {

namespace {

/// Bilinear sample of a float image at (x, y) (pixel centres at integers); false outside.
bool sampleBilinear(ConstImageView img, float x, float y, float* out) {
    const int w = img.width(), h = img.height(), ch = img.channels();
    if (!(x >= 0 && y >= 0 && x <= w - 1 && y <= h - 1)) return false;
    const int x0 = std::min(int(x), w - 1), y0 = std::min(int(y), h - 1);
    const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
    const float ux = x - x0, uy = y - y0;
    const float* r0 = img.row<float>(y0);
    const float* r1 = img.row<float>(y1);
    for (int c = 0; c < ch; ++c) {
        const float a = ux == 0 ? r0[x0 * ch + c] : r0[x0 * ch + c] * (1 - ux) + r0[x1 * ch + c] * ux;
        const float b = ux == 0 ? r1[x0 * ch + c] : r1[x0 * ch + c] * (1 - ux) + r1[x1 * ch + c] * ux;
        out[c] = uy == 0 ? a : a * (1 - uy) + b * uy;
    }
    return true;
}

/// Where a tool may copy from in input frame f: U8 255 on valid pixels.
Expected<Image> validPixels(RetimeScene& scene, int f, ValidPixels valid, int validObject) {
    if (valid == ValidPixels::Object) {
        auto m = scene.masks().mask(validObject, f);
        if (!m) return m.error();
        return (*m)->clone();
    }
    auto ab = scene.backgroundAlpha(f);
    if (!ab) return ab.error();
    Image v(ab->width(), ab->height(), 1, PixelType::U8);
    for (int y = 0; y < v.height(); ++y)
        for (int x = 0; x < v.width(); ++x) v.at<std::uint8_t>(x, y) = ab->at<float>(x, y) >= 0.5f ? 255 : 0;
    return v;
}

FillResult emptyResult(int w, int h, int ch) { return {Image(w, h, ch, PixelType::Float), Image(w, h, 1, PixelType::U8)}; }

/// Copy R(p) = V(frame(p))(p + o(p)) into the region where the source pixel is valid.
template <class Fetch>
Expected<FillResult> fetchFill(RetimeScene& scene, ConstImageView region, ValidPixels valid, int validObject, Fetch fetch) {
    const int w = region.width(), h = region.height(), ch = scene.clip().info().channels;
    FillResult r = emptyResult(w, h, ch);
    std::map<int, std::pair<FramePtr, Image>> sources;
    std::vector<float> px(ch);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!region.at<std::uint8_t>(x, y)) continue;
            int f;
            glm::vec2 o;
            fetch(x, y, f, o);
            auto it = sources.find(f);
            if (it == sources.end()) {
                auto v = scene.clip().frame(f);
                if (!v) return v.error();
                auto ok = validPixels(scene, f, valid, validObject);
                if (!ok) return ok.error();
                it = sources.emplace(f, std::make_pair(*v, std::move(*ok))).first;
            }
            const float sx = x + o.x, sy = y + o.y;
            const int rx = int(std::lround(sx)), ry = int(std::lround(sy));
            if (rx < 0 || ry < 0 || rx >= w || ry >= h || !it->second.second.at<std::uint8_t>(rx, ry)) continue;
            if (!sampleBilinear(it->second.first->view(), sx, sy, px.data())) continue;
            for (int c = 0; c < ch; ++c) r.content.at<float>(x, y, c) = px[c];
            r.filled.at<std::uint8_t>(x, y) = 255;
        }
    return r;
}

Image polygonRegion(int w, int h, const std::vector<glm::vec2>& poly) {
    return lassoMask(w, h, poly, FillRule::NonZero, PixelType::U8);
}

}  // namespace

Expected<cv::Matx33d> BackgroundAligner::homography(int from, int to, Progress& progress) {
    if (m_static || from == to) return cv::Matx33d::eye();
    if (from > to) {
        auto h = homography(to, from, progress);
        if (!h) return h.error();
        if ((*h)(2, 2) == 0) return *h;
        cv::Matx33d inv = h->inv();
        return cv::Matx33d(inv * (1.0 / inv(2, 2)));
    }
    auto it = m_cache.find({from, to});
    if (it != m_cache.end()) return it->second;
    // Consecutive frames are matched and the steps chained: N − 1 estimates serve every pair.
    cv::Matx33d H = cv::Matx33d::eye();
    for (int k = from; k < to; ++k) {
        auto st = m_cache.find({k, k + 1});
        cv::Matx33d step;
        if (st != m_cache.end()) {
            step = st->second;
        } else {
            auto a = m_scene.clip().frame(k), b = m_scene.clip().frame(k + 1);
            if (!a) return a.error();
            if (!b) return b.error();
            auto ma = m_scene.objectUnion(k), mb = m_scene.objectUnion(k + 1);
            if (!ma) return ma.error();
            if (!mb) return mb.error();
            auto bm = vision::estimateBackgroundMotion((*a)->view(), (*b)->view(), ma->view(), mb->view(),
                                                       m_scene.document().backgroundMotion, progress);
            if (!bm && bm.error().kind == ErrorKind::Cancelled) return bm.error();
            // No reliable background match between the two: paths through them are unusable (zero).
            step = bm ? bm->homography : cv::Matx33d::zeros();
            m_cache[{k, k + 1}] = step;
        }
        if (step(2, 2) == 0) {
            m_cache[{from, to}] = cv::Matx33d::zeros();
            return cv::Matx33d::zeros();
        }
        H = step * H;
        H = H * (1.0 / H(2, 2));
    }
    m_cache[{from, to}] = H;
    return H;
}

Expected<Image> BackgroundAligner::align(ConstImageView image, int from, int to, Image* coverage, Progress& progress) {
    auto H = homography(from, to, progress);
    if (!H) return H.error();
    if ((*H)(2, 2) == 0) {  // unusable pair
        if (coverage) *coverage = Image(image.width(), image.height(), 1, PixelType::U8);
        return Image(image.width(), image.height(), image.channels(), PixelType::Float);
    }
    if (m_static || from == to) {
        if (coverage) {
            *coverage = Image(image.width(), image.height(), 1, PixelType::U8);
            for (int y = 0; y < image.height(); ++y)
                for (int x = 0; x < image.width(); ++x) coverage->at<std::uint8_t>(x, y) = 255;
        }
        return image.type() == PixelType::Float ? Image::copyOf(image) : convert(image, PixelType::Float);
    }
    return vision::alignByHomography(image, *H, image.width(), image.height(), coverage);
}

Expected<FillResult> temporalFill(RetimeScene& scene, BackgroundAligner& aligner, int t, ConstImageView holes,
                                  int maxDistance, ValidPixels valid, int validObject, Progress& progress) {
    const int w = holes.width(), h = holes.height(), ch = scene.clip().info().channels;
    FillResult r = emptyResult(w, h, ch);
    Image remaining = Image::copyOf(holes);
    long count = 0;
    PixelRect box{w, h, 0, 0};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (remaining.at<std::uint8_t>(x, y)) {
                ++count;
                box = {std::min(box.x0, x), std::min(box.y0, y), std::max(box.x1, x + 1), std::max(box.y1, y + 1)};
            }
    const int n = scene.frameCount();
    for (int d = 1; d <= maxDistance && count > 0; ++d) {
        for (int t2 : {t - d, t + d}) {
            if (t2 < 0 || t2 >= n || count == 0) continue;
            auto v = scene.clip().frame(t2);
            if (!v) return v.error();
            auto ok = validPixels(scene, t2, valid, validObject);
            if (!ok) return ok.error();
            Image okF = convert(ok->view(), PixelType::Float);
            Image cov;
            auto av = aligner.align((*v)->view(), t2, t, &cov, progress);
            if (!av) return av.error();
            auto aok = aligner.align(okF.view(), t2, t, nullptr, progress);
            if (!aok) return aok.error();
            for (int y = box.y0; y < box.y1; ++y)
                for (int x = box.x0; x < box.x1; ++x) {
                    if (!remaining.at<std::uint8_t>(x, y)) continue;
                    if (cov.at<std::uint8_t>(x, y) != 255 || aok->at<float>(x, y) < 0.999f) continue;
                    for (int c = 0; c < ch; ++c) r.content.at<float>(x, y, c) = av->at<float>(x, y, c);
                    r.filled.at<std::uint8_t>(x, y) = 255;
                    remaining.at<std::uint8_t>(x, y) = 0;
                    --count;
                }
        }
        if (progress.cancelled()) return Error::cancelled();
    }
    return r;
}

Expected<FillResult> patchFill(RetimeScene& scene, ConstImageView region, int srcFrame, glm::vec2 offset, ValidPixels valid,
                               int validObject, Progress&) {
    const int f = std::clamp(srcFrame, 0, scene.frameCount() - 1);
    return fetchFill(scene, region, valid, validObject, [&](int, int, int& frame, glm::vec2& o) {
        frame = f;
        o = offset;
    });
}

Expected<Image> anchorOffsets(int width, int height, int t, const std::vector<AnchorPoint>& anchors, Progress& progress) {
    Image mask(width, height, 1, PixelType::U8);
    Image values(width, height, 3, PixelType::Float);
    // The mean offset is taken out and added back: diffusion reproduces constants, and this way
    // exactly (zeros stay zeros), so one translation everywhere is exactly a patch copy.
    double mean[3] = {0, 0, 0};
    for (const AnchorPoint& a : anchors) {
        mean[0] += a.src.x - a.dst.x;
        mean[1] += a.src.y - a.dst.y;
        mean[2] += a.srcFrame - t;
    }
    for (double& m : mean) m /= std::max<std::size_t>(1, anchors.size());
    for (const AnchorPoint& a : anchors) {
        const int x = std::clamp(int(std::floor(a.dst.x)), 0, width - 1), y = std::clamp(int(std::floor(a.dst.y)), 0, height - 1);
        mask.at<std::uint8_t>(x, y) = 255;
        values.at<float>(x, y, 0) = float(a.src.x - a.dst.x - mean[0]);
        values.at<float>(x, y, 1) = float(a.src.y - a.dst.y - mean[1]);
        values.at<float>(x, y, 2) = float(a.srcFrame - t - mean[2]);
    }
    solvers::DiffusionParams p;
    p.converged = true;  // an offset map must be smooth, not the pass's approximation
    auto D = solvers::diffuse(mask.view(), values.view(), p, progress);
    if (!D) return D.error();
    for (int y = 0; y < height; ++y) {
        float* d = D->row<float>(y);
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < 3; ++c) d[3 * x + c] += float(mean[c]);
    }
    return D;
}

Expected<FillResult> anchorFill(RetimeScene& scene, ConstImageView region, int t, const std::vector<AnchorPoint>& anchors,
                                ValidPixels valid, int validObject, Progress& progress) {
    auto D = anchorOffsets(region.width(), region.height(), t, anchors, progress);
    if (!D) return D.error();
    const int n = scene.frameCount();
    return fetchFill(scene, region, valid, validObject, [&](int x, int y, int& frame, glm::vec2& o) {
        o = {D->at<float>(x, y, 0), D->at<float>(x, y, 1)};
        frame = std::clamp(t + int(std::lround(D->at<float>(x, y, 2))), 0, n - 1);
    });
}

Expected<glm::vec2> meanFlow(RetimeScene& scene, int from, ConstImageView region, Progress& progress) {
    if (from + 1 >= scene.frameCount()) return glm::vec2(0, 0);
    auto flow = vision::FlowCache::global().get(scene.clip().source(), from, from + 1, vision::DisFlowParams{},
                                                scene.clip().colorSpace(), progress);
    if (!flow) return flow.error();
    double sx = 0, sy = 0, n = 0;
    for (int y = 0; y < region.height(); ++y)
        for (int x = 0; x < region.width(); ++x)
            if (region.at<std::uint8_t>(x, y) >= 128) {
                sx += (*flow)->forward.at<float>(x, y, 0);
                sy += (*flow)->forward.at<float>(x, y, 1);
                ++n;
            }
    return n > 0 ? glm::vec2(float(sx / n), float(sy / n)) : glm::vec2(0, 0);
}

Expected<glm::vec2> meanFlowAt(RetimeScene& scene, int from, glm::vec2 p, Progress& progress) {
    const int w = scene.clip().info().width, h = scene.clip().info().height;
    Image win(w, h, 1, PixelType::U8);
    const int cx = int(std::floor(p.x)), cy = int(std::floor(p.y));
    for (int y = cy - 2; y <= cy + 2; ++y)
        for (int x = cx - 2; x <= cx + 2; ++x)
            if (x >= 0 && y >= 0 && x < w && y < h) win.at<std::uint8_t>(x, y) = 255;
    return meanFlow(scene, from, win.view(), progress);
}

Expected<std::optional<PlacedFill>> placeFill(RetimeScene& scene, const Fill& f, int t, Progress& progress) {
    const int last = f.last.value_or(f.frame);
    if (t < f.frame || t > last) return std::optional<PlacedFill>();
    const int w = scene.clip().info().width, h = scene.clip().info().height;
    PlacedFill p;
    p.offset = f.offset.size() == 2 ? glm::vec2(f.offset[0], f.offset[1]) : glm::vec2(0, 0);
    std::vector<glm::vec2> region = toVec2(f.region);
    for (const Anchor& a : f.anchors) p.anchors.push_back({{a.dst[0], a.dst[1]}, {a.src[0], a.src[1]}, a.srcFrame});
    if (f.propagate == Propagation::Lasso) {
        region = lassoAt(f.regionKeys, t);
        const auto base = lassoAt(f.regionKeys, f.frame);
        auto centroid = [](const std::vector<glm::vec2>& poly) {
            glm::vec2 c(0, 0);
            for (auto q : poly) c += q;
            return poly.empty() ? c : c / float(poly.size());
        };
        if (!region.empty() && !base.empty()) {
            const glm::vec2 d = centroid(region) - centroid(base);
            for (AnchorPoint& a : p.anchors) a.dst += d;
        }
    } else if (f.propagate == Propagation::Flow) {
        glm::vec2 moved(0, 0);
        for (int k = f.frame; k < t; ++k) {
            if (!region.empty()) {
                std::vector<glm::vec2> shifted = region;
                for (auto& q : shifted) q += moved;
                Image m = polygonRegion(w, h, shifted);
                auto mf = meanFlow(scene, k, m.view(), progress);
                if (!mf) return mf.error();
                moved += *mf;
            }
            for (AnchorPoint& a : p.anchors) {
                auto mf = meanFlowAt(scene, k, a.dst, progress);
                if (!mf) return mf.error();
                a.dst += *mf;
            }
        }
        for (auto& q : region) q += moved;
    }
    if (!region.empty()) p.region = polygonRegion(w, h, region);
    return std::optional<PlacedFill>(std::move(p));
}

Expected<Image> renderFrame(RetimeScene& scene, BackgroundAligner& aligner, int t, Progress& progress, Image* holesOut) {
    auto comp = scene.composite(t, progress);
    if (!comp) return comp.error();
    const RetimeDocument& d = scene.document();
    const int w = comp->preview.width(), h = comp->preview.height(), ch = comp->preview.channels();
    Image remaining = comp->mismatch.clone();
    // The guide is the frame itself outside the holes (its gradients there are the frame's) and
    // R inside them.
    Image content = comp->preview.clone();
    auto anyLeft = [&] {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (remaining.at<std::uint8_t>(x, y)) return true;
        return false;
    };
    auto take = [&](const FillResult& r) {
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (r.filled.at<std::uint8_t>(x, y) && remaining.at<std::uint8_t>(x, y)) {
                    for (int c = 0; c < ch; ++c) content.at<float>(x, y, c) = r.content.at<float>(x, y, c);
                    remaining.at<std::uint8_t>(x, y) = 0;
                }
    };
    const bool holes = anyLeft();
    if (holes) {
        for (const Fill& f : d.fills) {
            auto placed = placeFill(scene, f, t, progress);
            if (!placed) return placed.error();
            if (!*placed) continue;
            Image target = remaining.clone();
            if (!(*placed)->region.empty())
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x)
                        if (!(*placed)->region.at<std::uint8_t>(x, y)) target.at<std::uint8_t>(x, y) = 0;
            const int vo = f.valid == ValidPixels::Object ? findObject(d, f.validObject) : -1;
            Expected<FillResult> r = Error::internal("unreachable");
            switch (f.kind) {
                case FillKind::Temporal:
                    r = temporalFill(scene, aligner, t, target.view(), f.maxDistance, f.valid, vo, progress);
                    break;
                case FillKind::Patch:
                    r = patchFill(scene, target.view(), f.srcFrame, (*placed)->offset, f.valid, vo, progress);
                    break;
                case FillKind::Anchors:
                    r = anchorFill(scene, target.view(), t, (*placed)->anchors, f.valid, vo, progress);
                    break;
            }
            if (!r) return r.error();
            take(*r);
        }
        if (d.autoFill && anyLeft()) {
            auto r = temporalFill(scene, aligner, t, remaining.view(), d.autoFillDistance, ValidPixels::Background, -1, progress);
            if (!r) return r.error();
            take(*r);
        }
    }
    Image out;
    if (holes) {
        auto filled = solvers::poissonFill(comp->preview.view(), comp->mismatch.view(), content.view(), d.poisson.params(), progress);
        if (!filled) return filled.error();
        out = std::move(*filled);
    } else {
        out = std::move(comp->preview);
    }
    if (Status s = scene.blendShutterObjects(t, out.view(), progress); !s) return s.error();
    if (holesOut) *holesOut = std::move(comp->mismatch);
    return out;
}

}  // namespace tl::retime
