#include "vision/interpolate.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "core/parallel.h"

namespace tl::vision {

namespace {


// Frames of up to 2^31 pixels: the splat keys hold a 32-bit source id for each of the two frames.
// The inputs as float, converted once when they are half, and each direction's splat score.
struct Prepared {
    Image aOwned, bOwned;
    ConstImageView a, b;
    Image scoreA, scoreB;  // 1-channel float
};

cv::Mat identityPlus(ConstImageView flow, float s) {
    const int w = flow.width(), h = flow.height();
    cv::Mat map(h, w, CV_32FC2);
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* f = flow.row<float>(y);
            float* m = map.ptr<float>(y);
            for (int x = 0; x < w; ++x) {
                m[2 * x] = float(x) + s * f[2 * x];
                m[2 * x + 1] = float(y) + s * f[2 * x + 1];
            }
        }
    });
    return map;
}

// score(p) = mean over channels |self(p) − other(p + flow(p))| + penalty · [occluded(p)].
Image splatScore(ConstImageView self, ConstImageView other, ConstImageView flow, ConstImageView occluded,
                 float penalty) {
    const int w = self.width(), h = self.height(), c = self.channels();
    cv::Mat warped;
    cv::remap(toMat(other), warped, identityPlus(flow, 1.0f), cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    Image score(w, h, 1, PixelType::Float);
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* s = self.row<float>(y);
            const float* o = warped.ptr<float>(y);
            const std::uint8_t* occ = occluded.row<std::uint8_t>(y);
            float* out = score.row<float>(y);
            for (int x = 0; x < w; ++x) {
                float d = 0.0f;
                for (int k = 0; k < c; ++k) d += std::abs(s[x * c + k] - o[x * c + k]);
                d /= float(c);
                out[x] = (std::isfinite(d) ? d : 1e6f) + (occ[x] ? penalty : 0.0f);
            }
        }
    });
    return score;
}

// Splat every pixel's motion to the cell around p + s · flow(p); the lowest score wins, ties to
// the lowest source id. A candidate is the 64-bit key (score bits << 32 | source id): positive
// floats order like their bit patterns, so an atomic minimum over keys gives the same winner
// whatever the thread count and order. Ids: A's pixels 0…n−1, B's n…2n−1 (the order of the
// sequential definition: A first, rows top to bottom).
void splat(ConstImageView flow, ConstImageView score, float s, std::uint32_t idBase, std::uint64_t* best) {
    const int w = flow.width(), h = flow.height();
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* f = flow.row<float>(y);
            const float* sc = score.row<float>(y);
            for (int x = 0; x < w; ++x) {
                const float fx = f[2 * x], fy = f[2 * x + 1];
                const float tx = float(x) + s * fx, ty = float(y) + s * fy;
                if (!std::isfinite(tx) || !std::isfinite(ty) || tx <= -1.0f || ty <= -1.0f || tx >= float(w) ||
                    ty >= float(h))
                    continue;
                const float clamped = std::min(std::max(sc[x], 0.0f), 3.0e38f);
                std::uint32_t bits;
                std::memcpy(&bits, &clamped, sizeof bits);
                const std::uint64_t key = (std::uint64_t(bits) << 32) | (idBase + std::uint32_t(y) * std::uint32_t(w) + std::uint32_t(x));
                const int x0 = int(std::floor(tx)), yb = int(std::floor(ty));
                const bool fracX = tx > float(x0), fracY = ty > float(yb);
                for (int dy = 0; dy <= (fracY ? 1 : 0); ++dy) {
                    const int yy = yb + dy;
                    if (yy < 0 || yy >= h) continue;
                    for (int dx = 0; dx <= (fracX ? 1 : 0); ++dx) {
                        const int xx = x0 + dx;
                        if (xx < 0 || xx >= w) continue;
                        std::atomic_ref<std::uint64_t> slot(best[std::size_t(yy) * w + xx]);
                        std::uint64_t cur = slot.load(std::memory_order_relaxed);
                        while (key < cur && !slot.compare_exchange_weak(cur, key, std::memory_order_relaxed)) {
                        }
                    }
                }
            }
        }
    });
}

// Pull–push: fill the pixels whose weight is 0 with the weighted mean of the valid motions,
// coarse to fine. `weight` is 1 for valid pixels, 0 for holes.
void pullPushFill(Image& ut, const Image& valid) {
    struct Level {
        cv::Mat value;   // CV_32FC2, weighted mean of the valid values under the cell
        cv::Mat weight;  // CV_32F, in [0, 1]
    };
    std::vector<Level> levels;
    levels.push_back({toMat(ut.view()).clone(), toMat(valid.view()).clone()});
    while (levels.back().value.cols > 1 || levels.back().value.rows > 1) {
        const Level& f = levels.back();
        const int w = (f.value.cols + 1) / 2, h = (f.value.rows + 1) / 2;
        Level c{cv::Mat(h, w, CV_32FC2, cv::Scalar(0, 0)), cv::Mat(h, w, CV_32F, cv::Scalar(0))};
        parallelFor(h, [&](int ya, int yb) {
            for (int y = ya; y < yb; ++y) {
                cv::Vec2f* cvRow = c.value.ptr<cv::Vec2f>(y);
                float* cwRow = c.weight.ptr<float>(y);
                for (int x = 0; x < w; ++x) {
                    float sw = 0, su = 0, sv = 0;
                    for (int dy = 0; dy < 2; ++dy) {
                        const int fy = std::min(2 * y + dy, f.value.rows - 1);
                        const cv::Vec2f* fv = f.value.ptr<cv::Vec2f>(fy);
                        const float* fw = f.weight.ptr<float>(fy);
                        for (int dx = 0; dx < 2; ++dx) {
                            const int fx = std::min(2 * x + dx, f.value.cols - 1);
                            sw += fw[fx];
                            su += fw[fx] * fv[fx][0];
                            sv += fw[fx] * fv[fx][1];
                        }
                    }
                    if (sw > 0) cvRow[x] = cv::Vec2f(su / sw, sv / sw);
                    cwRow[x] = std::min(sw, 1.0f);
                }
            }
        });
        levels.push_back(std::move(c));
    }
    for (int l = int(levels.size()) - 2; l >= 0; --l) {
        Level& f = levels[l];
        const Level& c = levels[l + 1];
        for (int y = 0; y < f.value.rows; ++y)
            for (int x = 0; x < f.value.cols; ++x) {
                const float wt = f.weight.at<float>(y, x);
                if (wt >= 1.0f) continue;
                const cv::Vec2f coarse = c.value.at<cv::Vec2f>(y / 2, x / 2);
                f.value.at<cv::Vec2f>(y, x) = f.value.at<cv::Vec2f>(y, x) * wt + coarse * (1.0f - wt);
                f.weight.at<float>(y, x) = 1.0f;
            }
    }
    levels[0].value.copyTo(toMat(ut.view()));
}

Status validate(const char* fn, ConstImageView a, ConstImageView b, const FlowPair& flow) {
    auto isFrame = [](ConstImageView v) {
        return (v.type() == PixelType::Float || v.type() == PixelType::Half) && v.channels() >= 1 && v.channels() <= 4 &&
               !v.empty();
    };
    auto isField = [&](const Image& f) {
        return f.type() == PixelType::Float && f.channels() == 2 && f.width() == a.width() && f.height() == a.height();
    };
    auto isMask = [&](const Image& m) {
        return m.type() == PixelType::U8 && m.channels() == 1 && m.width() == a.width() && m.height() == a.height();
    };
    if (!isFrame(a) || !isFrame(b) || a.spec() != b.spec())
        return Error::badInput(std::string(fn) + ": needs two float or half frames of one size and channel count; got " +
                               std::to_string(a.width()) + "x" + std::to_string(a.height()) + "x" + std::to_string(a.channels()) +
                               " and " + std::to_string(b.width()) + "x" + std::to_string(b.height()) + "x" +
                               std::to_string(b.channels()) + ".");
    if (!isField(flow.forward) || !isField(flow.backward) || !isMask(flow.forwardOcclusion) ||
        !isMask(flow.backwardOcclusion))
        return Error::badInput(std::string(fn) + ": the flow pair is not of a " + std::to_string(a.width()) + "x" +
                               std::to_string(a.height()) + " frame pair (compute it with computeFlowPair).");
    return {};
}

Prepared prepare(ConstImageView a, ConstImageView b, const FlowPair& flow, const InterpolateParams& p) {
    Prepared r;
    r.a = a;
    r.b = b;
    if (a.type() != PixelType::Float) {
        r.aOwned = convert(a, PixelType::Float);
        r.a = r.aOwned.view();
    }
    if (b.type() != PixelType::Float) {
        r.bOwned = convert(b, PixelType::Float);
        r.b = r.bOwned.view();
    }
    r.scoreA = splatScore(r.a, r.b, flow.forward, flow.forwardOcclusion, p.occlusionPenalty);
    r.scoreB = splatScore(r.b, r.a, flow.backward, flow.backwardOcclusion, p.occlusionPenalty);
    return r;
}

Image flowAt(const Prepared& pr, const FlowPair& flow, float t) {
    const int w = pr.a.width(), h = pr.a.height();
    const std::size_t n = std::size_t(w) * h;
    std::vector<std::uint64_t> best(n, ~std::uint64_t(0));
    splat(flow.forward, pr.scoreA, t, 0, best.data());
    splat(flow.backward, pr.scoreB, 1.0f - t, std::uint32_t(n), best.data());
    Image ut(w, h, 2, PixelType::Float);
    Image valid(w, h, 1, PixelType::Float);
    std::atomic<bool> anyHole{false};
    parallelFor(h, [&](int y0, int y1) {
        bool hole = false;
        for (int y = y0; y < y1; ++y) {
            float* u = ut.row<float>(y);
            float* v = valid.row<float>(y);
            for (int x = 0; x < w; ++x) {
                const std::uint64_t key = best[std::size_t(y) * w + x];
                if (key == ~std::uint64_t(0)) {
                    hole = true;
                    continue;
                }
                // The winner's motion: +F(p) for A's pixels, −G(q) for B's.
                std::uint32_t id = std::uint32_t(key & 0xffffffffu);
                const bool fromB = id >= n;
                if (fromB) id -= std::uint32_t(n);
                const int sx = int(id % std::uint32_t(w)), sy = int(id / std::uint32_t(w));
                const float* m = (fromB ? flow.backward : flow.forward).row<float>(sy) + 2 * sx;
                u[2 * x] = fromB ? -m[0] : m[0];
                u[2 * x + 1] = fromB ? -m[1] : m[1];
                v[x] = 1.0f;
            }
        }
        if (hole) anyHole = true;
    });
    const bool holes = anyHole.load();
    if (holes) pullPushFill(ut, valid);
    return ut;
}

Image render(const Prepared& pr, const FlowPair& flow, const Image& ut, float t, const InterpolateParams& p) {
    const int w = pr.a.width(), h = pr.a.height(), c = pr.a.channels();
    cv::Mat mapA = identityPlus(ut.view(), -t), mapB = identityPlus(ut.view(), 1.0f - t);
    const int interp = p.cubic ? cv::INTER_CUBIC : cv::INTER_LINEAR;
    cv::Mat sa, sb, fa, gb;
    cv::remap(toMat(pr.a), sa, mapA, cv::noArray(), interp, cv::BORDER_REPLICATE);
    cv::remap(toMat(pr.b), sb, mapB, cv::noArray(), interp, cv::BORDER_REPLICATE);
    if (p.occlusionAware) {
        cv::remap(toMat(flow.forward.view()), fa, mapA, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
        cv::remap(toMat(flow.backward.view()), gb, mapB, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    }
    Image out(w, h, c, PixelType::Float);
    const float inv2s2 = 1.0f / (2.0f * p.consistencySigmaPx * p.consistencySigmaPx);
    auto inside = [&](float x, float y) { return x >= -0.5f && y >= -0.5f && x <= float(w) - 0.5f && y <= float(h) - 0.5f; };
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* u = ut.row<float>(y);
            const float* ma = mapA.ptr<float>(y);
            const float* mb = mapB.ptr<float>(y);
            const float* pa = sa.ptr<float>(y);
            const float* pb = sb.ptr<float>(y);
            float* o = out.row<float>(y);
            for (int x = 0; x < w; ++x) {
                float wa = 1.0f - t, wb = t;
                if (p.occlusionAware) {
                    const float* f = fa.ptr<float>(y) + 2 * x;
                    const float* g = gb.ptr<float>(y) + 2 * x;
                    const float dax = f[0] - u[2 * x], day = f[1] - u[2 * x + 1];
                    const float dbx = g[0] + u[2 * x], dby = g[1] + u[2 * x + 1];
                    float va = std::exp(-(dax * dax + day * day) * inv2s2);
                    float vb = std::exp(-(dbx * dbx + dby * dby) * inv2s2);
                    if (!inside(ma[2 * x], ma[2 * x + 1])) va = 0.0f;
                    if (!inside(mb[2 * x], mb[2 * x + 1])) vb = 0.0f;
                    if ((1.0f - t) * va + t * vb >= 1e-3f * ((1.0f - t) + t)) {
                        wa = (1.0f - t) * va;
                        wb = t * vb;
                    }
                }
                const float norm = 1.0f / (wa + wb);
                for (int k = 0; k < c; ++k) o[x * c + k] = (wa * pa[x * c + k] + wb * pb[x * c + k]) * norm;
            }
        }
    });
    return out;
}

}  // namespace

Expected<Image> intermediateFlow(ConstImageView a, ConstImageView b, const FlowPair& flow, float t,
                                 const InterpolateParams& p) {
    if (Status s = validate("intermediateFlow", a, b, flow); !s) return s.error();
    if (!(t >= 0.0f && t <= 1.0f)) return Error::badInput("intermediateFlow: t is " + std::to_string(t) + "; expected 0 to 1.");
    Prepared pr = prepare(a, b, flow, p);
    return flowAt(pr, flow, t);
}

Expected<Image> interpolateFrame(ConstImageView a, ConstImageView b, const FlowPair& flow, float t,
                                 const InterpolateParams& p) {
    if (Status s = validate("interpolateFrame", a, b, flow); !s) return s.error();
    if (!(t >= 0.0f && t <= 1.0f)) return Error::badInput("interpolateFrame: t is " + std::to_string(t) + "; expected 0 to 1.");
    Prepared pr = prepare(a, b, flow, p);
    return render(pr, flow, flowAt(pr, flow, t), t, p);
}

Expected<std::vector<Image>> interpolateFrames(ConstImageView a, ConstImageView b, const FlowPair& flow, int k,
                                               const InterpolateParams& p, Progress& progress) {
    if (Status s = validate("interpolateFrames", a, b, flow); !s) return s.error();
    if (k < 0) return Error::badInput("interpolateFrames: k is " + std::to_string(k) + "; expected 0 or more.");
    std::vector<Image> frames;
    if (!progress.step("interpolation", 0, k)) return Error::cancelled();
    if (k == 0) return frames;
    Prepared pr = prepare(a, b, flow, p);
    for (int i = 1; i <= k; ++i) {
        const float t = float(i) / float(k + 1);
        frames.push_back(render(pr, flow, flowAt(pr, flow, t), t, p));
        if (!progress.step("interpolation", i, k)) return Error::cancelled();
    }
    return frames;
}

}  // namespace tl::vision
