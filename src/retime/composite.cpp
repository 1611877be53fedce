#include "retime/composite.h"

#include <cmath>
#include <cstring>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/parallel.h"
#include "retime/reconstruct/fill.h"
#include "temporal/shutter_function.h"
#include "vision/flow_cache.h"
#include "vision/interpolate.h"

namespace tl::retime {

namespace {

Image maskToAlpha(ConstImageView mask) {
    Image a = Image::uninitialized({mask.width(), mask.height(), 1, PixelType::Float});
    parallelFor(mask.height(), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const std::uint8_t* m = mask.row<std::uint8_t>(y);
            float* o = a.row<float>(y);
            for (int x = 0; x < mask.width(); ++x) o[x] = m[x] * (1.0f / 255.0f);
        }
    });
    return a;
}

/// RGBA premultiplied by the mask: rgb·m, m.
Image premultiplied(ConstImageView colour, ConstImageView mask) {
    const int w = colour.width(), h = colour.height(), ch = colour.channels();
    Image out = Image::uninitialized({w, h, 4, PixelType::Float});
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* c = colour.row<float>(y);
            const std::uint8_t* m = mask.row<std::uint8_t>(y);
            float* o = out.row<float>(y);
            for (int x = 0; x < w; ++x) {
                const float a = m[x] * (1.0f / 255.0f);
                for (int k = 0; k < 3; ++k) o[4 * x + k] = c[x * ch + k] * a;
                o[4 * x + 3] = a;
            }
        }
    });
    return out;
}

/// Split premultiplied RGBA into straight colour of `channels` channels and alpha.
void unpremultiply(ConstImageView rgba, int channels, Image& colour, Image& alpha) {
    const int w = rgba.width(), h = rgba.height();
    colour = Image(w, h, channels, PixelType::Float);
    alpha = Image::uninitialized({w, h, 1, PixelType::Float});
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* p = rgba.row<float>(y);
            float* c = colour.row<float>(y);
            float* a = alpha.row<float>(y);
            for (int x = 0; x < w; ++x) {
                const float al = std::clamp(p[4 * x + 3], 0.0f, 1.0f);
                a[x] = al;
                const float inv = al > 1e-6f ? 1.0f / p[4 * x + 3] : 0.0f;
                for (int k = 0; k < 3; ++k) c[x * channels + k] = p[4 * x + k] * inv;
                if (channels == 4) c[x * channels + 3] = 1.0f;
            }
        }
    });
}

}  // namespace

Image ObjectLayer::alphaImage() const { return mask ? maskToAlpha(mask->view()) : Image::copyOf(alpha.view()); }

Image shiftImage(ConstImageView image, glm::vec2 shift) {
    const int w = image.width(), h = image.height(), ch = image.channels();
    const float fx = std::floor(shift.x), fy = std::floor(shift.y);
    const float ux = shift.x - fx, uy = shift.y - fy;  // out(p) = image(p − shift)
    const int ix = int(fx), iy = int(fy);
    if (ux == 0 && uy == 0) {  // whole pixels: row copies, in the image's own sample type
        Image out(w, h, ch, image.type());
        const std::size_t px = image.spec().pixelBytes();
        parallelFor(h, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const int sy = y - iy;
                if (sy < 0 || sy >= h) continue;
                const int x0 = std::max(0, ix), x1 = std::min(w, w + ix);
                if (x1 <= x0) continue;
                std::memcpy(out.view().rowBytes(y) + x0 * px, image.rowBytes(sy) + (x0 - ix) * px, (x1 - x0) * px);
            }
        });
        return out;
    }
    Image out(w, h, ch, PixelType::Float);
    // p − shift = p − ix − ux − iy − uy: between source pixels (x − ix − 1, x − ix) with weight ux on the first.
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* o = out.row<float>(y);
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < ch; ++c) {
                    float v = 0;
                    for (int dy = 0; dy < 2; ++dy) {
                        const float wy = dy == 0 ? 1 - uy : uy;
                        if (wy == 0) continue;
                        const int sy = y - iy - dy;
                        if (sy < 0 || sy >= h) continue;
                        for (int dx = 0; dx < 2; ++dx) {
                            const float wx = dx == 0 ? 1 - ux : ux;
                            if (wx == 0) continue;
                            const int sx = x - ix - dx;
                            if (sx < 0 || sx >= w) continue;
                            v += wx * wy * image.row<float>(sy)[sx * ch + c];
                        }
                    }
                    o[x * ch + c] = v;
                }
        }
    });
    return out;
}

double objectSpeed(const RetimeObject& o, double t) {
    double rho = 1.0;
    for (const TimeKey& k : o.timeMap)
        if (k.t <= t) rho = k.speed;
    return rho;
}

Expected<ObjectLayer> RetimeScene::sampled(int o, int t, double tau, glm::vec2 shift, Progress& progress) {
    const int n = frameCount();
    ObjectLayer L;
    L.tau = tau;
    const RetimeObject& obj = m_d.objects[o];
    const double k0 = std::floor(tau);
    const double u = tau - k0;
    const bool interp = obj.sampling == Sampling::Interpolated && u > 1e-4 && u < 1 - 1e-4 && k0 >= 0 && k0 + 1 < n;
    if (!interp) {
        const int k = nearestFrame(tau, n);
        auto f = m_clip.frame(k);
        if (!f) return f.error();
        auto m = m_masks.mask(o, k);
        if (!m) return m.error();
        L.frame = *f;
        L.mask = *m;
    } else {
        const int a = int(k0), b = a + 1;
        auto fa = m_clip.frame(a), fb = m_clip.frame(b);
        if (!fa) return fa.error();
        if (!fb) return fb.error();
        auto ma = m_masks.mask(o, a), mb = m_masks.mask(o, b);
        if (!ma) return ma.error();
        if (!mb) return mb.error();
        // The flow of the object's own layers (the object on black): the background and the other
        // objects do not pull on its motion where they cross.
        vision::DisFlowParams fp;
        Image la = premultiplied((*fa)->view(), (*ma)->view()), lb = premultiplied((*fb)->view(), (*mb)->view());
        auto flow = vision::FlowCache::global().getOrCompute(
            m_clip.id() + "|retime-object:" + m_masks.identity(o), a, b, fp, m_clip.colorSpace(),
            [&]() { return vision::computeFlowPair(la.view(), lb.view(), fp, progress); });
        if (!flow) return flow.error();
        auto mid = vision::interpolateFrame(la.view(), lb.view(), **flow, float(u), m_d.interpolation);
        if (!mid) return mid.error();
        unpremultiply(mid->view(), (*fa)->channels(), L.owned, L.alpha);
    }
    const int k = nearestFrame(tau, n);
    const bool whole = shift.x == std::floor(shift.x) && shift.y == std::floor(shift.y);
    if (L.mask && !(m_aligner && k != t) && whole && (shift.x != 0 || shift.y != 0)) {
        // A whole-pixel shift of a plain sample: the mask moves as it is, no float alpha.
        L.owned = shiftImage(L.colour(), shift);
        L.frame.reset();
        L.mask = std::make_shared<const Image>(shiftImage(L.mask->view(), shift));
        return L;
    }
    if ((m_aligner && k != t) || shift.x != 0 || shift.y != 0) {
        if (L.mask) {
            L.alpha = maskToAlpha(L.mask->view());
            L.mask.reset();
        }
    }
    if (m_aligner && k != t) {
        auto c = m_aligner->align(L.colour(), k, t, nullptr, progress);
        if (!c) return c.error();
        auto a = m_aligner->align(L.alpha.view(), k, t, nullptr, progress);
        if (!a) return a.error();
        L.owned = std::move(*c);
        L.frame.reset();
        L.alpha = std::move(*a);
    }
    if (shift.x != 0 || shift.y != 0) {
        L.owned = shiftImage(L.colour(), shift);
        L.frame.reset();
        L.alpha = shiftImage(L.alpha.view(), shift);
    }
    return L;
}

Expected<ObjectLayer> RetimeScene::shutterLayer(int o, int t, double tau, glm::vec2 shift, Progress& progress) {
    const RetimeObject& obj = m_d.objects[o];
    const std::vector<float> base = obj.shutter.weights.empty() ? std::vector<float>{1.0f} : obj.shutter.weights;
    const double rho = obj.shutter.naturalBlur ? objectSpeed(obj, t) : 1.0;
    const int sub = obj.shutter.naturalBlur ? std::max(1, int(std::ceil(std::abs(rho) - 1e-9))) : 1;
    const double c = (base.size() - 1) / 2.0;
    temporal::ShutterFunction s;
    std::vector<Image> layers;
    std::vector<ConstImageView> views;
    int channels = 3;
    for (std::size_t j = 0; j < base.size(); ++j)
        for (int k = 0; k < sub; ++k) {
            const double offset = sub > 1 ? (double(j) - c + (k + 0.5) / sub - 0.5) : (double(j) - c);
            const int f = nearestFrame(tau + rho * offset, frameCount());
            auto fr = m_clip.frame(f);
            if (!fr) return fr.error();
            auto m = m_masks.mask(o, f);
            if (!m) return m.error();
            channels = (*fr)->channels();
            Image layer = premultiplied((*fr)->view(), (*m)->view());
            if (m_aligner && f != t) {  // each frame's layer moved to where the scene is in frame t
                Image coverage;
                auto aligned = m_aligner->align(layer.view(), f, t, &coverage, progress);
                if (!aligned) return aligned.error();
                // A pair the background motion cannot relate keeps its layer where it is rather
                // than dropping out of the sum.
                if (cv::countNonZero(toMat(coverage.view())) > 0) layer = std::move(*aligned);
            }
            layers.push_back(std::move(layer));
            s.weights.push_back(base[j] / sub);
        }
    for (const Image& l : layers) views.push_back(l.view());
    Image sum(layers[0].width(), layers[0].height(), 4, PixelType::Float);
    if (Status st = temporal::shutterSum(s, views, sum.view(), true); !st) return st.error();
    ObjectLayer L;
    L.tau = tau;
    unpremultiply(sum.view(), channels, L.owned, L.alpha);
    if (shift.x != 0 || shift.y != 0) {
        L.owned = shiftImage(L.owned.view(), shift);
        L.alpha = shiftImage(L.alpha.view(), shift);
    }
    return L;
}

Expected<ObjectLayer> RetimeScene::layer(int o, int t, Progress& progress) {
    const RetimeObject& obj = m_d.objects[o];
    const double tau = evaluateTimeMap(obj.timeMap, t);
    const glm::vec2 shift = evaluateShift(obj.shift, t);
    if (obj.removed) {
        ObjectLayer L;
        L.tau = tau;
        auto f = m_clip.frame(t);
        if (!f) return f.error();
        L.frame = *f;
        L.alpha = Image(m_clip.info().width, m_clip.info().height, 1, PixelType::Float);
        return L;
    }
    if (!obj.shutter.weights.empty() || obj.shutter.naturalBlur) return shutterLayer(o, t, tau, shift, progress);
    return sampled(o, t, tau, shift, progress);
}

Expected<Image> RetimeScene::backgroundAlpha(int t) {
    const int w = m_clip.info().width, h = m_clip.info().height;
    Image ab(w, h, 1, PixelType::Float);
    std::vector<FramePtr> masks;
    for (int o = 0; o < int(m_d.objects.size()); ++o) {
        if (!m_d.objects[o].source.empty()) continue;  // a duplicate's original is counted once
        auto m = m_masks.mask(o, t);
        if (!m) return m.error();
        masks.push_back(*m);
    }
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* a = ab.row<float>(y);
            for (int x = 0; x < w; ++x) {
                float v = 1.0f;
                for (const FramePtr& m : masks) v *= 1.0f - m->row<std::uint8_t>(y)[x] * (1.0f / 255.0f);
                a[x] = v;
            }
        }
    });
    return ab;
}

Expected<Image> RetimeScene::objectUnion(int f) {
    auto ab = backgroundAlpha(f);
    if (!ab) return ab.error();
    Image u(ab->width(), ab->height(), 1, PixelType::U8);
    for (int y = 0; y < u.height(); ++y)
        for (int x = 0; x < u.width(); ++x) u.at<std::uint8_t>(x, y) = ab->at<float>(x, y) < 0.5f ? 255 : 0;
    return u;
}

Expected<CompositeFrame> RetimeScene::composite(int t, Progress& progress) {
    auto v = m_clip.frame(t);
    if (!v) return v.error();
    std::vector<FramePtr> originals;  // every original mask at t (a duplicate's once)
    for (int o = 0; o < int(m_d.objects.size()); ++o) {
        if (!m_d.objects[o].source.empty()) continue;
        auto m = m_masks.mask(o, t);
        if (!m) return m.error();
        originals.push_back(*m);
    }
    std::vector<ObjectLayer> layers;
    for (int o : compositingOrder(m_d)) {
        const RetimeObject& obj = m_d.objects[o];
        if (obj.removed || !obj.shutter.weights.empty() || obj.shutter.naturalBlur) continue;
        auto L = layer(o, t, progress);
        if (!L) return L.error();
        layers.push_back(std::move(*L));
    }
    const ConstImageView V = (*v)->view();
    const int w = V.width(), h = V.height(), ch = V.channels();
    CompositeFrame out{Image::uninitialized({w, h, ch, PixelType::Float}), Image(w, h, 1, PixelType::U8),
                       Image::uninitialized({w, h, 1, PixelType::U8})};
    std::vector<ConstImageView> colours, alphas;
    for (const ObjectLayer& L : layers) {
        colours.push_back(L.colour());
        alphas.push_back(L.mask ? L.mask->view() : L.alpha.view());  // U8 ≥ 128 or float ≥ ½
    }
    auto covers = [&](std::size_t k, int x, int y) {
        return alphas[k].type() == PixelType::U8 ? alphas[k].row<std::uint8_t>(y)[x] >= 128
                                                 : alphas[k].row<float>(y)[x] >= 0.5f;
    };
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* vb = V.row<float>(y);
            std::uint8_t* bg = out.background.row<std::uint8_t>(y);
            float* p = out.preview.row<float>(y);
            std::uint8_t* hole = out.mismatch.row<std::uint8_t>(y);
            for (int x = 0; x < w; ++x) {
                // Binary masks: A_B = Π (1 − M_o) ≥ ½ exactly when no original mask is set.
                bool visible = true;
                for (const FramePtr& m : originals) visible = visible && m->row<std::uint8_t>(y)[x] < 128;
                bg[x] = visible ? 255 : 0;
                const float* src = nullptr;
                for (std::size_t k = 0; k < colours.size(); ++k)
                    if (covers(k, x, y)) {
                        src = colours[k].row<float>(y) + x * ch;
                        break;
                    }
                if (!src && visible) src = vb + x * ch;
                if (src) {
                    for (int c = 0; c < ch; ++c) p[x * ch + c] = src[c];
                } else {
                    hole[x] = 255;
                    for (int c = 0; c < ch; ++c) p[x * ch + c] = 0.0f;
                    if (ch == 4) p[x * ch + 3] = 1.0f;
                }
            }
        }
    });
    return out;
}

Status RetimeScene::blendShutterObjects(int t, ImageView frame, Progress& progress) {
    const std::vector<int> order = compositingOrder(m_d);
    const int ch = frame.channels();
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const RetimeObject& obj = m_d.objects[*it];
        if (obj.removed || (obj.shutter.weights.empty() && !obj.shutter.naturalBlur)) continue;
        auto L = layer(*it, t, progress);
        if (!L) return L.error();
        const ConstImageView c = L->colour();
        parallelFor(frame.height(), [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float* f = frame.row<float>(y);
                const float* s = c.row<float>(y);
                const float* a = L->alpha.row<float>(y);
                for (int x = 0; x < frame.width(); ++x)
                    for (int k = 0; k < std::min(ch, 3); ++k) f[x * ch + k] = a[x] * s[x * ch + k] + (1 - a[x]) * f[x * ch + k];
            }
        });
    }
    return {};
}

Expected<MismatchSlice> RetimeScene::mismatchSlice(int t, int selected, Progress& progress) {
    auto comp = composite(t, progress);
    if (!comp) return comp.error();
    const int w = m_clip.info().width, h = m_clip.info().height;
    MismatchSlice s{std::move(comp->mismatch), Image(w, h, 1, PixelType::U8), Image()};
    for (int o = 0; o < int(m_d.objects.size()); ++o) {
        auto L = layer(o, t, progress);
        if (!L) return L.error();
        const Image alpha = L->alphaImage();
        if (o == selected) s.selected = Image(w, h, 1, PixelType::U8);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (alpha.at<float>(x, y) >= 0.5f) {
                    s.objects.at<std::uint8_t>(x, y) = 255;
                    if (o == selected) s.selected.at<std::uint8_t>(x, y) = 255;
                }
    }
    return s;
}

Expected<int> objectAt(RetimeScene& scene, int t, int x, int y, Progress& progress) {
    for (int i = 0; i < int(scene.document().objects.size()); ++i) {
        auto layer = scene.layer(i, t, progress);
        if (!layer) return layer.error();
        const Image a = layer->alphaImage();
        if (x >= 0 && y >= 0 && x < a.width() && y < a.height() && a.at<float>(x, y) >= 0.5f) return i;
    }
    return -1;
}

std::vector<glm::vec2> holeOutline(ConstImageView mismatch, int x, int y, int growPx) {
    const cv::Mat holes = toMat(mismatch) > 127;
    if (x < 0 || y < 0 || x >= holes.cols || y >= holes.rows || !holes.at<std::uint8_t>(y, x)) return {};
    cv::Mat labels;
    cv::connectedComponents(holes, labels, 8);
    cv::Mat hole = labels == labels.at<int>(y, x);
    if (growPx > 0) cv::dilate(hole, hole, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * growPx + 1, 2 * growPx + 1)));
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(hole, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    std::vector<glm::vec2> out;
    if (!contours.empty())
        for (const cv::Point& q : contours.front()) out.emplace_back(float(q.x), float(q.y));
    return out;
}

}  // namespace tl::retime
