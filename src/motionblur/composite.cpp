#include "motionblur/composite.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "core/parallel.h"
#include "motionblur/gpu_convolve.h"
#include "vision/patch_inpaint.h"

namespace tl::motionblur {

bool LayerObject::moving() const {
    if (!field.empty()) return maxFieldLength(field.view()) >= 1.0f;
    for (const Kernel& k : kernels)
        if (!k.isDirac()) return true;
    return false;
}

float LayerObject::reach() const {
    if (!field.empty()) return maxFieldLength(field.view()) + 1.0f;
    float r = 0;
    for (const Kernel& k : kernels) r = std::max(r, k.reach());
    return r;
}

namespace {

PixelRect grow(PixelRect r, int by, int W, int H) {
    return {std::max(r.x0 - by, 0), std::max(r.y0 - by, 0), std::min(r.x1 + by, W), std::min(r.y1 + by, H)};
}

std::vector<PixelRect> objectBounds(const std::vector<std::uint16_t>& depth, int W, int H, int n) {
    std::vector<PixelRect> b(n, PixelRect{W, H, 0, 0});
    for (int y = 0; y < H; ++y) {
        const std::uint16_t* d = depth.data() + static_cast<std::size_t>(y) * W;
        for (int x = 0; x < W; ++x) {
            PixelRect& r = b[d[x]];
            r.x0 = std::min(r.x0, x);
            r.x1 = std::max(r.x1, x + 1);
            r.y0 = std::min(r.y0, y);
            r.y1 = std::max(r.y1, y + 1);
        }
    }
    return b;
}

glm::vec2 directionAt(const LayerObject& o, int x, int y) {
    if (!o.field.empty()) {
        const float* f = o.field.row<float>(y) + 2 * x;
        float l = std::sqrt(f[0] * f[0] + f[1] * f[1]);
        return l >= 1e-3f ? glm::vec2(f[0] / l, f[1] / l) : glm::vec2(0.0f);
    }
    return o.direction;
}

/// Reflect index i back and forth inside [0, m): 0 1 … m−1 m−1 … 0 0 1 …
inline int pingPong(int i, int m) {
    int r = i % (2 * m);
    return r < m ? r : 2 * m - 1 - r;
}

/// mirrorInpaint with the objects' bounds already found (the compositor finds them once).
int mirrorInpaintIn(const CompositeInput& in, int k, ImageView premult, PixelRect box);
int patchFillIn(const CompositeInput& in, int k, ImageView premult, PixelRect box, Progress& progress);

}  // namespace

int patchFill(const CompositeInput& in, int k, ImageView premult, Progress& progress) {
    return patchFillIn(in, k, premult,
                       objectBounds(*in.depth, in.photo.width(), in.photo.height(), static_cast<int>(in.objects.size()))[k],
                       progress);
}

int mirrorInpaint(const CompositeInput& in, int k, ImageView premult) {
    return mirrorInpaintIn(in, k, premult, objectBounds(*in.depth, in.photo.width(), in.photo.height(),
                                                        static_cast<int>(in.objects.size()))[k]);
}

namespace {

/// From a pixel (x, y) of a nearer object, the walk along the motion (O_k's, or the pixel's
/// owner's when O_k is static) to O_k: `steps` (0 when O_k is not reached within R, or
/// another object comes first), the sense, and one step (a pixel along the major axis).
struct ExitAlong {
    int steps = 0, sign = 0;
    glm::vec2 step{0.0f};
};
ExitAlong exitAlong(const CompositeInput& in, int k, int x, int y, int R) {
    const int W = in.photo.width(), H = in.photo.height();
    const std::vector<std::uint16_t>& depth = *in.depth;
    const int owner = depth[static_cast<std::size_t>(y) * W + x];
    const glm::vec2 dir = in.objects[k].moving() ? directionAt(in.objects[k], x, y) : directionAt(in.objects[owner], x, y);
    const float major = std::max(std::abs(dir.x), std::abs(dir.y));
    ExitAlong out;
    if (major < 1e-6f) return out;
    out.step = dir / major;
    const glm::vec2 pc(x + 0.5f, y + 0.5f);
    for (int sign = 1; sign >= -1; sign -= 2) {
        for (int t = 1; t <= R && (out.steps == 0 || t < out.steps); ++t) {
            const int qx = static_cast<int>(std::floor(pc.x + sign * t * out.step.x));
            const int qy = static_cast<int>(std::floor(pc.y + sign * t * out.step.y));
            if (qx < 0 || qy < 0 || qx >= W || qy >= H) break;
            const int dq = depth[static_cast<std::size_t>(qy) * W + qx];
            if (dq > k) continue;
            if (dq == k) {
                out.steps = t;
                out.sign = sign;
            }
            break;
        }
    }
    return out;
}

/// Where object k can be revealed (step 2): within R = the blurs' reach (O_k's kernel radius +
/// the largest nearer one + 2 px) of O_k, inside its box grown by R, with each pixel's distance
/// to O_k. Nothing when no object is nearer or nothing moves.
struct RevealZone {
    int R = 0;
    PixelRect region;
    cv::Mat dist;  // CV_32F over `region`: distance to the nearest O_k pixel
};
std::optional<RevealZone> revealZone(const CompositeInput& in, int k, PixelRect box) {
    const int W = in.photo.width(), H = in.photo.height(), n = static_cast<int>(in.objects.size());
    bool nearMoving = false;
    float nearReach = 0;
    for (int j = k + 1; j < n; ++j) {
        nearMoving |= in.objects[j].moving();
        nearReach = std::max(nearReach, in.objects[j].reach());
    }
    if (k == n - 1 || (!in.objects[k].moving() && !nearMoving) || box.empty()) return std::nullopt;
    RevealZone z;
    z.R = static_cast<int>(std::ceil(in.objects[k].reach() + nearReach)) + 2;
    z.region = grow(box, z.R, W, H);
    cv::Mat notK(z.region.height(), z.region.width(), CV_8U);
    for (int y = 0; y < z.region.height(); ++y) {
        const std::uint16_t* d = in.depth->data() + static_cast<std::size_t>(y + z.region.y0) * W + z.region.x0;
        std::uint8_t* m = notK.ptr<std::uint8_t>(y);
        for (int x = 0; x < z.region.width(); ++x) m[x] = d[x] == k ? 0 : 255;
    }
    cv::distanceTransform(notK, z.dist, cv::DIST_L2, 3);
    return z;
}

int mirrorInpaintIn(const CompositeInput& in, int k, ImageView premult, PixelRect box) {
    const int W = in.photo.width(), H = in.photo.height();
    const std::vector<std::uint16_t>& depth = *in.depth;
    const std::optional<RevealZone> zone = revealZone(in, k, box);
    if (!zone) return 0;
    const int R = zone->R;
    const PixelRect region = zone->region;
    const cv::Mat& dist = zone->dist;

    auto depthAt = [&](int x, int y) { return static_cast<int>(depth[static_cast<std::size_t>(y) * W + x]); };
    std::atomic<int> filled{0};
    parallelFor(region.height(), [&](int b, int e) {
        int count = 0;
        for (int ry = b; ry < e; ++ry) {
            int y = ry + region.y0;
            const float* drow = dist.ptr<float>(ry);
            float* out = premult.row<float>(y);
            for (int x = region.x0; x < region.x1; ++x) {
                int owner = depthAt(x, y);
                if (owner <= k || drow[x - region.x0] > float(R)) continue;
                const ExitAlong exit = exitAlong(in, k, x, y, R);
                if (exit.steps == 0) continue;
                const int bestA = exit.steps, bestSign = exit.sign;
                const glm::vec2 s = exit.step, pc(x + 0.5f, y + 0.5f);
                // The run of O_k pixels after the exit, as long as the mirror needs (a pixels).
                int m = 0;
                int qx = 0, qy = 0;
                for (int t = bestA; t < 2 * bestA; ++t) {
                    qx = static_cast<int>(std::floor(pc.x + bestSign * t * s.x));
                    qy = static_cast<int>(std::floor(pc.y + bestSign * t * s.y));
                    if (qx < 0 || qy < 0 || qx >= W || qy >= H || depthAt(qx, qy) != k) break;
                    ++m;
                }
                int idx = pingPong(bestA - 1, m);
                qx = static_cast<int>(std::floor(pc.x + bestSign * (bestA + idx) * s.x));
                qy = static_cast<int>(std::floor(pc.y + bestSign * (bestA + idx) * s.y));
                const float* src = in.photo.row<float>(qy) + 3 * qx;
                float* o = out + 4 * x;
                o[0] = src[0];
                o[1] = src[1];
                o[2] = src[2];
                o[3] = 1.0f;
                ++count;
            }
        }
        filled += count;
    });
    return filled.load();
}

int patchFillIn(const CompositeInput& in, int k, ImageView premult, PixelRect box, Progress& progress) {
    const int W = in.photo.width(), H = in.photo.height();
    const std::vector<std::uint16_t>& depth = *in.depth;
    const std::optional<RevealZone> zone = revealZone(in, k, box);
    if (!zone) return 0;
    const int R = zone->R;
    const PixelRect region = zone->region;
    const cv::Mat& dist = zone->dist;
    // The hole: what the blur can reveal, the nearer objects' pixels from which a walk along the
    // motion meets O_k within R (the mirror's pixels).
    cv::Mat inHole(region.height(), region.width(), CV_8U, cv::Scalar(0));
    parallelFor(region.height(), [&](int b, int e) {
        for (int y = b; y < e; ++y)
            for (int x = 0; x < region.width(); ++x) {
                const int gx = x + region.x0, gy = y + region.y0;
                if (depth[static_cast<std::size_t>(gy) * W + gx] > k && dist.at<float>(y, x) <= float(R) &&
                    exitAlong(in, k, gx, gy, R).steps > 0)
                    inHole.at<std::uint8_t>(y, x) = 255;
            }
    });
    const cv::Rect hb = cv::boundingRect(inHole);
    if (hb.area() == 0) return 0;
    // The sources: O_k's pixels around the hole, two reaches wide, so the texture comes from
    // near where it is missing.
    const PixelRect holeBox{hb.x + region.x0, hb.y + region.y0, hb.x + hb.width + region.x0, hb.y + hb.height + region.y0};
    const PixelRect crop = grow(holeBox, 2 * R + 16, W, H);
    const int cw = crop.width(), chh = crop.height();
    Image image(cw, chh, 3, PixelType::Float), hole(cw, chh, 1, PixelType::U8), source(cw, chh, 1, PixelType::U8);
    int holes = 0;
    for (int y = 0; y < chh; ++y)
        for (int x = 0; x < cw; ++x) {
            const int gx = x + crop.x0, gy = y + crop.y0;
            const float* s = in.photo.row<float>(gy) + 3 * gx;
            for (int c = 0; c < 3; ++c) image.at<float>(x, y, c) = s[c];
            const bool fill = gx >= region.x0 && gx < region.x1 && gy >= region.y0 && gy < region.y1 &&
                              inHole.at<std::uint8_t>(gy - region.y0, gx - region.x0);
            hole.at<std::uint8_t>(x, y) = fill ? 255 : 0;
            source.at<std::uint8_t>(x, y) = depth[static_cast<std::size_t>(gy) * W + gx] == k ? 255 : 0;
            holes += fill;
        }
    SilentProgress inner;
    if (!vision::patchInpaint(image.view(), hole.view(), source.view(), {}, inner))
        return mirrorInpaintIn(in, k, premult, box);  // no patch of O_k to copy from
    if (progress.cancelled()) return 0;
    for (int y = 0; y < chh; ++y) {
        float* out = premult.row<float>(y + crop.y0);
        for (int x = 0; x < cw; ++x) {
            if (!hole.at<std::uint8_t>(x, y)) continue;
            float* o = out + 4 * (x + crop.x0);
            for (int c = 0; c < 3; ++c) o[c] = image.at<float>(x, y, c);
            o[3] = 1.0f;
        }
    }
    return holes;
}

}  // namespace

Expected<Image> compositeLayers(const CompositeInput& in, Progress& progress) {
    const int W = in.photo.width(), H = in.photo.height();
    const std::vector<std::uint16_t>& depth = *in.depth;
    const int n = static_cast<int>(in.objects.size());
    std::vector<PixelRect> bounds = objectBounds(depth, W, H, n);
    std::vector<float> reach(n);
    for (int k = 0; k < n; ++k) reach[k] = in.objects[k].reach();

    Image B(W, H, 4, PixelType::Float);
    Image P(W, H, 4, PixelType::Float);
    std::array<Image, 3> Q;
    PixelRect dirty{};
    for (int k = 0; k < n; ++k) {
        const LayerObject& o = in.objects[k];
        PixelRect box = bounds[k];
        if (box.empty()) continue;
        float nearReach = 0;
        for (int j = k + 1; j < n; ++j) nearReach = std::max(nearReach, reach[j]);
        int fillDepth = static_cast<int>(std::ceil(reach[k] + nearReach)) + 2;
        PixelRect region = grow(grow(box, fillDepth, W, H), static_cast<int>(std::ceil(reach[k])) + 1, W, H);

        // 1. M_k I_k (premultiplied) and M_k; clear what the previous object left.
        for (int y = dirty.y0; y < dirty.y1; ++y)
            std::fill(P.row<float>(y) + 4 * dirty.x0, P.row<float>(y) + 4 * dirty.x1, 0.0f);
        dirty = region;
        parallelFor(box.height(), [&](int b, int e) {
            for (int y = box.y0 + b; y < box.y0 + e; ++y) {
                const std::uint16_t* d = depth.data() + static_cast<std::size_t>(y) * W;
                const float* s = in.photo.row<float>(y);
                float* p = P.row<float>(y);
                for (int x = box.x0; x < box.x1; ++x)
                    if (d[x] == k) {
                        p[4 * x] = s[3 * x];
                        p[4 * x + 1] = s[3 * x + 1];
                        p[4 * x + 2] = s[3 * x + 2];
                        p[4 * x + 3] = 1.0f;
                    }
            }
        });
        // 2. Disocclusions.
        if (in.inpaint) {
            if (in.fill == RevealedFill::Patch) patchFillIn(in, k, P.view(), box, progress);
            else mirrorInpaintIn(in, k, P.view(), box);
            if (progress.cancelled()) return Error::cancelled();
        }
        if (!progress.step("composite", k + 0.5, n)) return Error::cancelled();

        // 3. Blur and compose.
        bool perChannel = !o.field.empty() ? false
                                           : !(o.kernels[0].taps == o.kernels[1].taps && o.kernels[1].taps == o.kernels[2].taps &&
                                               o.kernels[0].originX == o.kernels[1].originX &&
                                               o.kernels[0].originY == o.kernels[1].originY &&
                                               o.kernels[1].originX == o.kernels[2].originX &&
                                               o.kernels[1].originY == o.kernels[2].originY);
        int passes = perChannel ? 3 : 1;
        for (int c = 0; c < passes; ++c) {
            if (Q[c].empty()) Q[c] = Image::uninitialized({W, H, 4, PixelType::Float});
            if (!o.field.empty()) {
                integrateField(P.view(), o.field.view(), o.fieldParams, Q[c].view(), region);
            } else if (in.gpu) {
                if (Status s = convolveGpu(*in.gpu, P.view(), o.kernels[c], Q[c].view()); !s) return s.error();
            } else {
                convolve(P.view(), o.kernels[c], Q[c].view(), region);
            }
        }
        parallelFor(region.height(), [&](int b, int e) {
            for (int y = region.y0 + b; y < region.y0 + e; ++y) {
                float* bp = B.row<float>(y);
                const float* q0 = Q[0].row<float>(y);
                const float* q1 = Q[passes == 3 ? 1 : 0].row<float>(y);
                const float* q2 = Q[passes == 3 ? 2 : 0].row<float>(y);
                for (int x = region.x0; x < region.x1; ++x) {
                    float* px = bp + 4 * x;
                    const float* r = q0 + 4 * x;
                    const float* g = q1 + 4 * x;
                    const float* bl = q2 + 4 * x;
                    px[0] = r[0] + (1.0f - r[3]) * px[0];
                    px[1] = g[1] + (1.0f - g[3]) * px[1];
                    px[2] = bl[2] + (1.0f - bl[3]) * px[2];
                    px[3] = g[3] + (1.0f - g[3]) * px[3];
                }
            }
        });
        // 4. Trail: the sharp object over its blur.
        if (o.trail && o.trailOpacity > 0.0f) {
            float a = o.trailOpacity;
            for (int y = box.y0; y < box.y1; ++y) {
                const std::uint16_t* d = depth.data() + static_cast<std::size_t>(y) * W;
                const float* s = in.photo.row<float>(y);
                float* bp = B.row<float>(y);
                for (int x = box.x0; x < box.x1; ++x)
                    if (d[x] == k) {
                        for (int c = 0; c < 3; ++c) bp[4 * x + c] = a * s[3 * x + c] + (1.0f - a) * bp[4 * x + c];
                        bp[4 * x + 3] = a + (1.0f - a) * bp[4 * x + 3];
                    }
            }
        }
        if (!progress.step("composite", k + 1, n)) return Error::cancelled();
    }

    Image out = Image::uninitialized({W, H, 3, PixelType::Float});
    parallelFor(H, [&](int b, int e) {
        for (int y = b; y < e; ++y) {
            const float* bp = B.row<float>(y);
            float* o = out.row<float>(y);
            for (int x = 0; x < W; ++x) {
                float a = bp[4 * x + 3];
                float inv = a > 1e-6f ? 1.0f / a : 0.0f;
                for (int c = 0; c < 3; ++c) o[3 * x + c] = bp[4 * x + c] * inv;
            }
        }
    });
    return out;
}

}  // namespace tl::motionblur
