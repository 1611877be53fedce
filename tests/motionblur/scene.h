#pragma once
// Test scenes with known ground truth: a textured disc moving over a textured background. The
// exposure is 64 sub-frames of the disc at start + (s / 64)·motion, s = 0 … 63, point-sampled at
// pixel centres and averaged: exact motion blur of that motion. The first sub-frame, the disc's
// mask at its start and the motion vector are the input a user would have.
#include <cmath>

#include <glm/vec2.hpp>

#include "core/image/image.h"
#include "motionblur/kernels.h"
#include "support/brick_texture.h"

namespace tl::motionblur::test {

struct DiscScene {
    int width = 240, height = 160;
    glm::vec2 centre{90.0f, 80.0f};
    float radius = 30.0f;
    glm::vec2 motion{40.0f, 0.0f};
    bool objectMoves = true;  // false: the background moves by −motion (a panning camera)
    bool bricks = false;      // a brick wall behind (support/brick_texture.h) instead of smooth waves
};

inline void backgroundColour(float x, float y, float* rgb) {
    rgb[0] = 0.25f + 0.15f * std::sin(0.31f * x) * std::cos(0.17f * y);
    rgb[1] = 0.45f + 0.2f * std::sin(0.13f * x + 0.7f * std::sin(0.05f * y));
    rgb[2] = 0.3f + 0.1f * std::cos(0.23f * y + 0.11f * x);
}

inline void objectColour(float u, float v, float* rgb) {
    rgb[0] = 0.85f + 0.1f * std::sin(0.5f * u);
    rgb[1] = 0.1f + 0.08f * std::cos(0.4f * v);
    rgb[2] = 0.12f + 0.1f * std::sin(0.3f * (u + v));
}

/// Sub-frame at time t ∈ [0, 1): Float, 3 channels, linear.
inline Image renderSubframe(const DiscScene& s, float t) {
    Image img(s.width, s.height, 3, PixelType::Float);
    glm::vec2 obj = s.objectMoves ? s.centre + t * s.motion : s.centre;
    glm::vec2 bgShift = s.objectMoves ? glm::vec2(0.0f) : -t * s.motion;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            float px = x + 0.5f, py = y + 0.5f;
            float* d = &img.at<float>(x, y, 0);
            float u = px - obj.x, v = py - obj.y;
            if (u * u + v * v < s.radius * s.radius) objectColour(u, v, d);
            else if (s.bricks) tl::test::brickColour(px - bgShift.x, py - bgShift.y, d);
            else backgroundColour(px - bgShift.x, py - bgShift.y, d);
        }
    return img;
}

inline Image renderGroundTruth(const DiscScene& s, int subframes = 64) {
    Image acc(s.width, s.height, 3, PixelType::Float);
    for (int i = 0; i < subframes; ++i) {
        Image f = renderSubframe(s, float(i) / subframes);
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width * 3; ++x) acc.row<float>(y)[x] += f.row<float>(y)[x] / subframes;
    }
    return acc;
}

/// The disc at its start: Float 1 channel, 1 inside.
inline Image discMask(const DiscScene& s) {
    Image m(s.width, s.height, 1, PixelType::Float);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            float u = x + 0.5f - s.centre.x, v = y + 0.5f - s.centre.y;
            m.at<float>(x, y) = u * u + v * v < s.radius * s.radius ? 1.0f : 0.0f;
        }
    return m;
}

/// PSNR over the pixels where `region` is set (3 channels, peak 1).
inline double regionPsnr(const Image& a, const Image& b, const Image& region) {
    double se = 0;
    long n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            if (region.at<float>(x, y) < 0.5f) continue;
            for (int c = 0; c < 3; ++c) {
                double d = double(a.at<float>(x, y, c)) - b.at<float>(x, y, c);
                se += d * d;
            }
            n += 3;
        }
    double mse = se / std::max<long>(n, 1);
    return mse <= 0 ? 200.0 : 10.0 * std::log10(1.0 / mse);
}

/// Mean SSIM (luma, 7 × 7 box windows, C1 = 0.01², C2 = 0.03²) over windows centred in `region`.
inline double regionSsim(const Image& a, const Image& b, const Image& region) {
    auto luma = [](const Image& im, int x, int y) {
        return 0.2126 * im.at<float>(x, y, 0) + 0.7152 * im.at<float>(x, y, 1) + 0.0722 * im.at<float>(x, y, 2);
    };
    const double C1 = 1e-4, C2 = 9e-4;
    double sum = 0;
    long n = 0;
    for (int y = 3; y < a.height() - 3; ++y)
        for (int x = 3; x < a.width() - 3; ++x) {
            if (region.at<float>(x, y) < 0.5f) continue;
            double ma = 0, mb = 0, va = 0, vb = 0, cov = 0;
            for (int j = -3; j <= 3; ++j)
                for (int i = -3; i <= 3; ++i) {
                    double p = luma(a, x + i, y + j), q = luma(b, x + i, y + j);
                    ma += p;
                    mb += q;
                    va += p * p;
                    vb += q * q;
                    cov += p * q;
                }
            ma /= 49;
            mb /= 49;
            va = va / 49 - ma * ma;
            vb = vb / 49 - mb * mb;
            cov = cov / 49 - ma * mb;
            sum += ((2 * ma * mb + C1) * (2 * cov + C2)) / ((ma * ma + mb * mb + C1) * (va + vb + C2));
            ++n;
        }
    return sum / std::max<long>(n, 1);
}

}  // namespace tl::motionblur::test
