#include "vision/flow.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/color/transfer.h"
#include "core/parallel.h"

namespace tl::vision {

namespace {

// t[k] = the linear value whose sRGB encoding is (k + 0.5) / 255: Y ≥ t[k] rounds to code k + 1.
// t[255] = +∞ pads the table for the branchless search.
const std::array<float, 256>& codeThresholds() {
    static const std::array<float, 256> t = [] {
        std::array<float, 256> r{};
        for (int k = 0; k < 255; ++k) r[k] = srgbToLinear((float(k) + 0.5f) / 255.0f);
        r[255] = std::numeric_limits<float>::infinity();
        return r;
    }();
    return t;
}

inline std::uint8_t encodeCode(float y, const std::array<float, 256>& t) {
    int idx = 0;
    for (int s = 128; s >= 1; s >>= 1)
        if (t[idx + s - 1] <= y) idx += s;
    return static_cast<std::uint8_t>(idx);
}

template <class T>
void greyRows(ConstImageView src, ImageView dst, int y0, int y1) {
    const auto& t = codeThresholds();
    const int c = src.channels(), w = src.width();
    for (int y = y0; y < y1; ++y) {
        const T* in = src.row<T>(y);
        std::uint8_t* out = dst.row<std::uint8_t>(y);
        if (c == 1) {
            for (int x = 0; x < w; ++x) out[x] = encodeCode(float(in[x]), t);
        } else {
            for (int x = 0; x < w; ++x) {
                const T* px = in + x * c;
                const float luma = 0.2126f * float(px[0]) + 0.7152f * float(px[1]) + 0.0722f * float(px[2]);
                out[x] = encodeCode(luma, t);
            }
        }
    }
}

bool isLinearFrame(ConstImageView v) {
    return (v.type() == PixelType::Float || v.type() == PixelType::Half) &&
           (v.channels() == 1 || v.channels() == 3 || v.channels() == 4);
}
bool isGreyCodes(ConstImageView v) { return v.type() == PixelType::U8 && v.channels() == 1; }

std::string describe(ConstImageView v) {
    return std::to_string(v.width()) + "x" + std::to_string(v.height()) + " " + std::to_string(v.channels()) +
           "-channel " + pixelTypeName(v.type());
}

[[maybe_unused]] bool isFlowField(ConstImageView v) { return v.type() == PixelType::Float && v.channels() == 2 && !v.empty(); }

// Bilinear sample of a 2-channel float field at (x, y), coordinates clamped to the frame.
inline void sampleFlow(ConstImageView f, float x, float y, float& u, float& v) {
    const int w = f.width(), h = f.height();
    x = std::clamp(x, 0.0f, float(w - 1));
    y = std::clamp(y, 0.0f, float(h - 1));
    const int x0 = std::min(int(x), w - 2 < 0 ? 0 : w - 2), y0 = std::min(int(y), h - 2 < 0 ? 0 : h - 2);
    const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
    const float fx = x - float(x0), fy = y - float(y0);
    const float* r0 = f.row<float>(y0);
    const float* r1 = f.row<float>(y1);
    const float w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
    u = w00 * r0[2 * x0] + w10 * r0[2 * x1] + w01 * r1[2 * x0] + w11 * r1[2 * x1];
    v = w00 * r0[2 * x0 + 1] + w10 * r0[2 * x1 + 1] + w01 * r1[2 * x0 + 1] + w11 * r1[2 * x1 + 1];
}

// One pass of the forward–backward check: the error (px, +∞ when leaving the frame) and/or the
// mask, whichever is asked for.
void checkConsistency(ConstImageView fwd, ConstImageView bwd, const DisFlowParams* p, Image* error, Image* mask) {
    const int w = fwd.width(), h = fwd.height();
    const float inf = std::numeric_limits<float>::infinity();
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* f = fwd.row<float>(y);
            float* e = error ? error->row<float>(y) : nullptr;
            std::uint8_t* m = mask ? mask->row<std::uint8_t>(y) : nullptr;
            for (int x = 0; x < w; ++x) {
                const float u = f[2 * x], v = f[2 * x + 1];
                const float qx = float(x) + u, qy = float(y) + v;
                const bool inside = std::isfinite(qx) && std::isfinite(qy) && qx >= -0.5f && qy >= -0.5f &&
                                    qx <= float(w) - 0.5f && qy <= float(h) - 0.5f;
                if (!inside) {
                    if (e) e[x] = inf;
                    if (m) m[x] = 255;
                    continue;
                }
                float gu, gv;
                sampleFlow(bwd, qx, qy, gu, gv);
                const float du = u + gu, dv = v + gv;
                const float d2 = du * du + dv * dv;
                if (e) e[x] = std::sqrt(d2);
                if (m) {
                    const float tol = p->occlusionRelTolerance * (u * u + v * v + gu * gu + gv * gv) +
                                      p->occlusionAbsTolerancePx * p->occlusionAbsTolerancePx;
                    m[x] = d2 > tol ? 255 : 0;
                }
            }
        }
    });
}

Expected<Image> greyFor(ConstImageView v) {
    if (isGreyCodes(v)) return Image::copyOf(v);
    return flowGrey(v);
}

Expected<Image> disFlow(const Image& ga, const Image& gb, const DisFlowParams& p) {
    const int preset = p.preset == DisPreset::UltraFast ? cv::DISOpticalFlow::PRESET_ULTRAFAST
                       : p.preset == DisPreset::Fast    ? cv::DISOpticalFlow::PRESET_FAST
                                                        : cv::DISOpticalFlow::PRESET_MEDIUM;
    cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(preset);
    if (p.finestScale >= 0) dis->setFinestScale(p.finestScale);
    if (p.patchSize >= 0) dis->setPatchSize(p.patchSize);
    if (p.patchStride >= 0) dis->setPatchStride(p.patchStride);
    if (p.gradientDescentIterations >= 0) dis->setGradientDescentIterations(p.gradientDescentIterations);
    if (p.variationalRefinementIterations >= 0) dis->setVariationalRefinementIterations(p.variationalRefinementIterations);
    if (p.variationalRefinementAlpha >= 0) dis->setVariationalRefinementAlpha(p.variationalRefinementAlpha);
    if (p.variationalRefinementGamma >= 0) dis->setVariationalRefinementGamma(p.variationalRefinementGamma);
    if (p.variationalRefinementDelta >= 0) dis->setVariationalRefinementDelta(p.variationalRefinementDelta);
    dis->setUseMeanNormalization(p.useMeanNormalization);
    dis->setUseSpatialPropagation(p.useSpatialPropagation);
    if (dis->getPatchSize() < 2 || dis->getPatchStride() < 1 || dis->getPatchStride() > dis->getPatchSize())
        return Error::badInput("computeFlow: patch stride " + std::to_string(dis->getPatchStride()) +
                               " must be 1 to the patch size (" + std::to_string(dis->getPatchSize()) + ").");
    // DIS needs the coarsest level to hold a patch; tiny frames are refused rather than crashed on.
    const int minSide = std::min(ga.width(), ga.height());
    if (minSide < dis->getPatchSize() << (std::max(dis->getFinestScale(), 0) + 1))
        return Error::badInput("computeFlow: a " + std::to_string(ga.width()) + "x" + std::to_string(ga.height()) +
                               " frame is too small for patches of " + std::to_string(dis->getPatchSize()) +
                               " px at finest scale " + std::to_string(dis->getFinestScale()) + ".");
    // DIS asserts continuous buffers; Image rows are padded to 64 bytes, so narrow frames
    // whose rows are not a multiple of that are copied.
    auto continuous = [](const Image& img) {
        cv::Mat m = toMat(img.view());
        return m.isContinuous() ? m : m.clone();
    };
    Image flow(ga.width(), ga.height(), 2, PixelType::Float);
    cv::Mat out = toMat(flow.view());
    cv::Mat target = out.isContinuous() ? out : cv::Mat();
    const void* before = target.data;
    try {
        dis->calc(continuous(ga), continuous(gb), target);
    } catch (const cv::Exception& e) {
        return Error::internal(std::string("computeFlow: OpenCV's DIS failed (") + e.what() + ").");
    }
    if (target.data != before) target.copyTo(out);  // computed elsewhere; keep ours
    return flow;
}

// A 5×5 window whose mean absolute difference is under 4 grey codes is a match.
constexpr float kVisibleWindowCost = 25.0f * 4.0f;

// Σ over a 5×5 window of |A(p + w) − B(p + w + v)|, B bilinear with clamped coordinates.
float windowCost(const cv::Mat& a, const cv::Mat& b, int px, int py, float vx, float vy) {
    const int w = a.cols, h = a.rows;
    float cost = 0.0f;
    for (int dy = -2; dy <= 2; ++dy) {
        const int ay = std::clamp(py + dy, 0, h - 1);
        const std::uint8_t* ar = a.ptr<std::uint8_t>(ay);
        const float by = std::clamp(float(ay) + vy, 0.0f, float(h - 1));
        const int by0 = std::min(int(by), h - 1), by1 = std::min(by0 + 1, h - 1);
        const float fy = by - float(by0);
        const std::uint8_t* b0 = b.ptr<std::uint8_t>(by0);
        const std::uint8_t* b1 = b.ptr<std::uint8_t>(by1);
        for (int dx = -2; dx <= 2; ++dx) {
            const int ax = std::clamp(px + dx, 0, w - 1);
            const float bx = std::clamp(float(ax) + vx, 0.0f, float(w - 1));
            const int bx0 = std::min(int(bx), w - 1), bx1 = std::min(bx0 + 1, w - 1);
            const float fx = bx - float(bx0);
            const float top = float(b0[bx0]) + fx * (float(b0[bx1]) - float(b0[bx0]));
            const float bot = float(b1[bx0]) + fx * (float(b1[bx1]) - float(b1[bx0]));
            cost += std::abs(float(ar[ax]) - (top + fy * (bot - top)));
        }
    }
    return cost;
}

Status checkPair(const char* fn, ConstImageView a, ConstImageView b) {
    const bool kinds = (isLinearFrame(a) && isLinearFrame(b)) || (isGreyCodes(a) && isGreyCodes(b));
    if (!kinds || a.width() != b.width() || a.height() != b.height() || a.empty())
        return Error::badInput(std::string(fn) + ": needs two frames of one size, linear float/half with 1, 3 or 4 "
                               "channels or 8-bit grey; got " + describe(a) + " and " + describe(b) + ".");
    return {};
}

}  // namespace

std::string flowParamsKey(const DisFlowParams& p) { return writeFields(p).dump(); }

Expected<Image> flowGrey(ConstImageView linear) {
    if (!isLinearFrame(linear) || linear.empty())
        return Error::badInput("flowGrey: needs a linear float or half frame with 1, 3 or 4 channels; got " +
                               describe(linear) + ".");
    Image grey(linear.width(), linear.height(), 1, PixelType::U8);
    ImageView dst = grey.view();
    parallelFor(linear.height(), [&](int y0, int y1) {
        if (linear.type() == PixelType::Float) greyRows<float>(linear, dst, y0, y1);
        else greyRows<half>(linear, dst, y0, y1);
    });
    return grey;
}

Expected<Image> computeFlow(ConstImageView from, ConstImageView to, const DisFlowParams& p) {
    if (Status s = checkPair("computeFlow", from, to); !s) return s.error();
    auto ga = greyFor(from);
    if (!ga) return ga.error();
    auto gb = greyFor(to);
    if (!gb) return gb.error();
    auto f = disFlow(*ga, *gb, p);
    if (!f || p.boundaryRadiusPx <= 0) return f;
    return refineMotionBoundaries(*ga, *gb, *f, p.boundaryRadiusPx);
}

Image refineMotionBoundaries(ConstImageView fromGrey, ConstImageView toGrey, ConstImageView flow, int radiusPx) {
    assert(isGreyCodes(fromGrey) && isGreyCodes(toGrey) && isFlowField(flow));
    const int w = flow.width(), h = flow.height();
    Image out = Image::copyOf(flow);
    if (radiusPx <= 0) return out;
    const cv::Mat a = toMat(fromGrey), b = toMat(toGrey);
    const int half = std::max(1, radiusPx / 2);
    const int dirs[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {1, -1}, {-1, 1}, {-1, -1}};
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* o = out.row<float>(y);
            for (int x = 0; x < w; ++x) {
                // A boundary: the flow spans more than 1 px in the 3×3 neighbourhood.
                float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f};
                for (int dy = -1; dy <= 1; ++dy) {
                    const float* r = flow.row<float>(std::clamp(y + dy, 0, h - 1));
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int xx = std::clamp(x + dx, 0, w - 1);
                        for (int c = 0; c < 2; ++c) {
                            lo[c] = std::min(lo[c], r[2 * xx + c]);
                            hi[c] = std::max(hi[c], r[2 * xx + c]);
                        }
                    }
                }
                if (!(hi[0] - lo[0] > 1.0f || hi[1] - lo[1] > 1.0f)) continue;
                const float* self = flow.row<float>(y) + 2 * x;
                float bestU = self[0], bestV = self[1];
                float best = windowCost(a, b, x, y, bestU, bestV);
                for (int d = 0; d < 8; ++d)
                    for (int dist : {half, radiusPx}) {
                        const int cx = std::clamp(x + dirs[d][0] * dist, 0, w - 1);
                        const int cy = std::clamp(y + dirs[d][1] * dist, 0, h - 1);
                        const float* c = flow.row<float>(cy) + 2 * cx;
                        const float cost = windowCost(a, b, x, y, c[0], c[1]);
                        if (cost < best) {
                            best = cost;
                            bestU = c[0];
                            bestV = c[1];
                        }
                    }
                o[2 * x] = bestU;
                o[2 * x + 1] = bestV;
            }
        }
    });
    return out;
}

Image consistencyError(ConstImageView forward, ConstImageView backward) {
    assert(isFlowField(forward) && isFlowField(backward));
    Image e(forward.width(), forward.height(), 1, PixelType::Float);
    checkConsistency(forward, backward, nullptr, &e, nullptr);
    return e;
}

Image occlusionMask(ConstImageView forward, ConstImageView backward, const DisFlowParams& p) {
    assert(isFlowField(forward) && isFlowField(backward));
    Image m(forward.width(), forward.height(), 1, PixelType::U8);
    checkConsistency(forward, backward, &p, nullptr, &m);
    return m;
}

Image fillOccludedFlow(ConstImageView fromGrey, ConstImageView toGrey, ConstImageView flow, ConstImageView occluded,
                       ConstImageView other, int maxDistancePx) {
    const cv::Mat ga = toMat(fromGrey), gb = toMat(toGrey);
    assert(isFlowField(flow) && occluded.type() == PixelType::U8 && occluded.width() == flow.width());
    const int w = flow.width(), h = flow.height();
    Image out = Image::copyOf(flow);
    const int axes[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const std::uint8_t* occ = occluded.row<std::uint8_t>(y);
            float* o = out.row<float>(y);
            for (int x = 0; x < w; ++x) {
                if (!occ[x]) continue;
                float bestRel = 0.0f, bu = 0.0f, bv = 0.0f;
                for (const auto& d : axes) {
                    // The nearest unoccluded pixel on each side along d.
                    const float* side[2] = {nullptr, nullptr};
                    for (int k = 0; k < 2; ++k) {
                        const int sx = k ? d[0] : -d[0], sy = k ? d[1] : -d[1];
                        for (int s = 1; s <= maxDistancePx; ++s) {
                            const int xx = x + s * sx, yy = y + s * sy;
                            if (xx < 0 || yy < 0 || xx >= w || yy >= h) break;
                            if (!occluded.row<std::uint8_t>(yy)[xx]) {
                                side[k] = flow.row<float>(yy) + 2 * xx;
                                break;
                            }
                        }
                    }
                    if (!side[0] || !side[1]) continue;
                    const float du = side[0][0] - side[1][0], dv = side[0][1] - side[1][1];
                    const float rel = du * du + dv * dv;
                    if (rel <= 1.0f || rel <= bestRel) continue;
                    // The other frame at p's position shows the occluder: its flow is −v there.
                    const float* o2 = other.row<float>(y) + 2 * x;
                    auto miss = [&](const float* v) { return std::hypot(o2[0] + v[0], o2[1] + v[1]); };
                    const float* keep = miss(side[0]) < miss(side[1]) ? side[1] : side[0];
                    const float ca = windowCost(ga, gb, x, y, side[0][0], side[0][1]);
                    const float cb = windowCost(ga, gb, x, y, side[1][0], side[1][1]);
                    if (std::min(ca, cb) < kVisibleWindowCost) keep = ca <= cb ? side[0] : side[1];
                    bestRel = rel;
                    bu = keep[0];
                    bv = keep[1];
                }
                if (bestRel > 0.0f) {
                    o[2 * x] = bu;
                    o[2 * x + 1] = bv;
                }
            }
        }
    });
    return out;
}

std::size_t FlowPair::byteSize() const {
    return forward.byteSize() + backward.byteSize() + forwardError.byteSize() + backwardError.byteSize() +
           forwardOcclusion.byteSize() + backwardOcclusion.byteSize();
}

Expected<FlowPair> computeFlowPair(ConstImageView a, ConstImageView b, const DisFlowParams& p, Progress& progress) {
    if (Status s = checkPair("computeFlowPair", a, b); !s) return s.error();
    if (!progress.step("optical flow", 0, 2)) return Error::cancelled();
    auto ga = greyFor(a);
    if (!ga) return ga.error();
    auto gb = greyFor(b);
    if (!gb) return gb.error();
    FlowPair r;
    auto fwd = disFlow(*ga, *gb, p);
    if (!fwd) return fwd.error();
    r.forward = p.boundaryRadiusPx > 0 ? refineMotionBoundaries(*ga, *gb, *fwd, p.boundaryRadiusPx) : std::move(*fwd);
    if (!progress.step("optical flow", 1, 2)) return Error::cancelled();
    auto bwd = disFlow(*gb, *ga, p);
    if (!bwd) return bwd.error();
    r.backward = p.boundaryRadiusPx > 0 ? refineMotionBoundaries(*gb, *ga, *bwd, p.boundaryRadiusPx) : std::move(*bwd);
    const int w = a.width(), h = a.height();
    r.forwardError = Image(w, h, 1, PixelType::Float);
    r.backwardError = Image(w, h, 1, PixelType::Float);
    r.forwardOcclusion = Image(w, h, 1, PixelType::U8);
    r.backwardOcclusion = Image(w, h, 1, PixelType::U8);
    checkConsistency(r.forward, r.backward, &p, &r.forwardError, &r.forwardOcclusion);
    checkConsistency(r.backward, r.forward, &p, &r.backwardError, &r.backwardOcclusion);
    if (p.boundaryRadiusPx > 0) {
        Image forward = fillOccludedFlow(*ga, *gb, r.forward, r.forwardOcclusion, r.backward, 4 * p.boundaryRadiusPx);
        r.backward = fillOccludedFlow(*gb, *ga, r.backward, r.backwardOcclusion, r.forward, 4 * p.boundaryRadiusPx);
        r.forward = std::move(forward);
    }
    if (!progress.step("optical flow", 2, 2)) return Error::cancelled();
    return r;
}

Image warp(ConstImageView image, ConstImageView flow) {
    assert(isFlowField(flow) && image.width() == flow.width() && image.height() == flow.height());
    const int w = flow.width(), h = flow.height();
    cv::Mat map(h, w, CV_32FC2);
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* f = flow.row<float>(y);
            float* m = map.ptr<float>(y);
            for (int x = 0; x < w; ++x) {
                m[2 * x] = float(x) + f[2 * x];
                m[2 * x + 1] = float(y) + f[2 * x + 1];
            }
        }
    });
    Image converted;
    ConstImageView src = image;
    if (image.type() != PixelType::Float) {
        converted = convert(image, PixelType::Float);
        src = converted.view();
    }
    Image out(w, h, image.channels(), PixelType::Float);
    cv::Mat dst = toMat(out.view());
    cv::remap(toMat(src), dst, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    return out;
}

}  // namespace tl::vision
