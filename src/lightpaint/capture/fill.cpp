#include "lightpaint/capture/fill.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <opencv2/imgproc.hpp>

#include "core/parallel.h"

namespace tl::lightpaint {

Image trimmedMean(std::span<const ConstImageView> frames, float trim, std::span<const float> lut) {
    if (frames.empty()) return {};
    const ImageSpec s = frames[0].spec();
    Image out(s.width, s.height, s.channels, PixelType::Float);
    const int k = static_cast<int>(frames.size());
    const int cut = std::min((k - 1) / 2, static_cast<int>(std::floor(trim * k)));
    const bool useLut = lut.size() == 256 && s.type == PixelType::U8;
    parallelFor(s.height, [&](int y0, int y1) {
        std::vector<float> v(k);
        for (int y = y0; y < y1; ++y) {
            float* d = out.row<float>(y);
            for (int x = 0; x < s.width; ++x)
                for (int c = 0; c < s.channels; ++c) {
                    if (useLut)
                        for (int i = 0; i < k; ++i) v[i] = lut[frames[i].row<std::uint8_t>(y)[x * s.channels + c]];
                    else
                        for (int i = 0; i < k; ++i) v[i] = sampleAsFloat(frames[i], x, y, c);
                    std::sort(v.begin(), v.end());
                    double sum = 0;
                    for (int i = cut; i < k - cut; ++i) sum += v[i];
                    d[x * s.channels + c] = static_cast<float>(sum / (k - 2 * cut));
                }
        }
    });
    return out;
}

namespace {

void gradientMagnitudes(ConstImageView img, const PixelRect& box, std::vector<float>& out) {
    const int c = img.channels();
    auto mean = [&](int x, int y) {
        float s = 0;
        for (int i = 0; i < std::min(c, 3); ++i) s += sampleAsFloat(img, x, y, i);
        return s / std::min(c, 3);
    };
    for (int y = box.y0; y < box.y1 - 1; ++y)
        for (int x = box.x0; x < box.x1 - 1; ++x) {
            const float v = mean(x, y);
            const float gx = mean(x + 1, y) - v, gy = mean(x, y + 1) - v;
            out.push_back(std::sqrt(gx * gx + gy * gy));
        }
}

float topMean(std::vector<float>& g, float fraction) {
    if (g.empty()) return 0.0f;
    const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(fraction * g.size())));
    std::nth_element(g.begin(), g.begin() + (n - 1), g.end(), std::greater<float>());
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) s += g[i];
    return static_cast<float>(s / n);
}

}  // namespace

float topGradientMean(ConstImageView img, const PixelRect& box, float fraction) {
    std::vector<float> g;
    gradientMagnitudes(img, box, g);
    return topMean(g, fraction);
}

float topGradientMeanPooled(std::span<const ConstImageView> imgs, const PixelRect& box, float fraction) {
    std::vector<float> g;
    for (const ConstImageView& v : imgs) gradientMagnitudes(v, box, g);
    return topMean(g, fraction);
}

PixelRect maskBounds(ConstImageView mask, int margin) {
    PixelRect r{mask.width(), mask.height(), 0, 0};
    for (int y = 0; y < mask.height(); ++y) {
        const float* m = mask.row<float>(y);
        for (int x = 0; x < mask.width(); ++x)
            if (m[x] > 0.5f) {
                r.x0 = std::min(r.x0, x);
                r.y0 = std::min(r.y0, y);
                r.x1 = std::max(r.x1, x + 1);
                r.y1 = std::max(r.y1, y + 1);
            }
    }
    if (r.empty()) return {};
    return {std::max(0, r.x0 - margin), std::max(0, r.y0 - margin), std::min(mask.width(), r.x1 + margin),
            std::min(mask.height(), r.y1 + margin)};
}

Image growMask(ConstImageView mask, int radius) {
    Image out = Image::copyOf(mask);
    if (radius <= 0) return out;
    cv::Mat m = toMat(out.view());
    cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius + 1, 2 * radius + 1});
    cv::dilate(m, m, k);
    return out;
}

Status fillRegion(ImageView image, ConstImageView mask, ConstImageView guide, float guideScale,
                  const solvers::PoissonParams& params, Progress& progress) {
    PixelRect b = maskBounds(mask, 2);
    if (b.empty()) return {};
    ImageView img = image.crop(b.x0, b.y0, b.width(), b.height());
    ConstImageView m = mask.crop(b.x0, b.y0, b.width(), b.height());
    ConstImageView g = guide.crop(b.x0, b.y0, b.width(), b.height());
    Image scaled(b.width(), b.height(), 3, PixelType::Float);
    for (int y = 0; y < b.height(); ++y)
        for (int x = 0; x < b.width() * 3; ++x) scaled.row<float>(y)[x] = guideScale * g.row<float>(y)[x];
    auto filled = solvers::poissonFill(img, m, scaled.view(), params, progress);
    if (!filled) return filled.error();
    for (int y = 0; y < b.height(); ++y) {
        const float* mm = m.row<float>(y);
        float* d = img.row<float>(y);
        const float* s = filled->row<float>(y);
        for (int x = 0; x < b.width(); ++x)
            if (mm[x] > 0.5f)
                for (int c = 0; c < 3; ++c) d[3 * x + c] = s[3 * x + c];
    }
    return {};
}

}  // namespace tl::lightpaint
