#include "lightpaint/capture/detect.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace tl::lightpaint {

Detection detectLights(ConstImageView rgb, const LightDetectParams& p) {
    const int w = rgb.width(), h = rgb.height();
    cv::Mat seeds(h, w, CV_8U), grown(h, w, CV_8U);
    const float tSeed = p.threshold - 1e-4f, tGrow = p.grow - 1e-4f;
    bool anySeed = false;
    for (int y = 0; y < h; ++y) {
        const float* s = rgb.row<float>(y);
        std::uint8_t* a = seeds.ptr<std::uint8_t>(y);
        std::uint8_t* b = grown.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x) {
            const float m = std::min(s[3 * x], std::min(s[3 * x + 1], s[3 * x + 2]));
            a[x] = m >= tSeed ? 255 : 0;
            b[x] = m >= tGrow ? 255 : 0;
            anySeed |= a[x] != 0;
        }
    }
    Detection out;
    out.labels = Image(w, h, 1, PixelType::Float);
    if (!anySeed) return out;
    // Hysteresis: keep the grown regions that contain a seed.
    cv::Mat lab;
    const int n = cv::connectedComponents(grown, lab, 8, CV_32S);
    std::vector<std::uint8_t> keep(n, 0);
    for (int y = 0; y < h; ++y) {
        const int* l = lab.ptr<int>(y);
        const std::uint8_t* a = seeds.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x)
            if (a[x]) keep[l[x]] = 1;
    }
    keep[0] = 0;
    cv::Mat mask(h, w, CV_8U);
    for (int y = 0; y < h; ++y) {
        const int* l = lab.ptr<int>(y);
        std::uint8_t* m = mask.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x) m[x] = keep[l[x]] ? 255 : 0;
    }
    if (p.closeRadius > 0) {
        cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * p.closeRadius + 1, 2 * p.closeRadius + 1});
        cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, k);
    }
    cv::Mat stats, cents;
    const int m = cv::connectedComponentsWithStats(mask, lab, stats, cents, 8, CV_32S);
    std::vector<int> newLabel(m, 0);
    for (int i = 1; i < m; ++i) {
        const int area = stats.at<int>(i, cv::CC_STAT_AREA);
        if (area < p.minArea) continue;
        LightRegion r;
        r.area = area;
        r.centre = {static_cast<float>(cents.at<double>(i, 0)) + 0.5f, static_cast<float>(cents.at<double>(i, 1)) + 0.5f};
        r.size = 2.0f * std::sqrt(area / 3.14159265f);
        r.box = {stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                 stats.at<int>(i, cv::CC_STAT_LEFT) + stats.at<int>(i, cv::CC_STAT_WIDTH),
                 stats.at<int>(i, cv::CC_STAT_TOP) + stats.at<int>(i, cv::CC_STAT_HEIGHT)};
        r.label = static_cast<int>(out.regions.size()) + 1;
        newLabel[i] = r.label;
        out.regions.push_back(r);
    }
    for (int y = 0; y < h; ++y) {
        const int* l = lab.ptr<int>(y);
        float* d = out.labels.row<float>(y);
        for (int x = 0; x < w; ++x) d[x] = static_cast<float>(newLabel[l[x]]);
    }
    return out;
}

Image saturatedMask(ConstImageView rgb, float threshold, ConstImageView exclude) {
    Image out(rgb.width(), rgb.height(), 1, PixelType::Float);
    const float t = threshold - 1e-4f;
    for (int y = 0; y < rgb.height(); ++y) {
        const float* s = rgb.row<float>(y);
        const float* e = exclude.empty() ? nullptr : exclude.row<float>(y);
        float* d = out.row<float>(y);
        for (int x = 0; x < rgb.width(); ++x) {
            const float m = std::min(s[3 * x], std::min(s[3 * x + 1], s[3 * x + 2]));
            d[x] = (m >= t && !(e && e[x] > 0.5f)) ? 1.0f : 0.0f;
        }
    }
    return out;
}

}  // namespace tl::lightpaint
