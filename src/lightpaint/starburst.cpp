#include "lightpaint/starburst.h"

#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace tl::lightpaint {

Image starburstKernel(const Starburst& s) {
    constexpr int N = 256;
    cv::Mat ap = cv::Mat::zeros(N, N, CV_32F);
    std::vector<cv::Point> poly;
    const double r = N / 8.0, rot = s.rotationDeg * CV_PI / 180.0;
    for (int k = 0; k < s.blades; ++k) {
        const double a = rot + 2.0 * CV_PI * k / s.blades;
        poly.emplace_back(static_cast<int>(std::lround(N / 2 + r * std::cos(a))),
                          static_cast<int>(std::lround(N / 2 + r * std::sin(a))));
    }
    cv::fillConvexPoly(ap, poly, cv::Scalar(1.0), cv::LINE_AA);
    cv::Mat planes[] = {ap, cv::Mat::zeros(N, N, CV_32F)}, complex, spec;
    cv::merge(planes, 2, complex);
    cv::dft(complex, complex);
    cv::split(complex, planes);
    cv::magnitude(planes[0], planes[1], spec);
    spec = spec.mul(spec);
    // Centre the spectrum (swap quadrants).
    cv::Mat shifted(N, N, CV_32F);
    for (int y = 0; y < N; ++y)
        for (int x = 0; x < N; ++x) shifted.at<float>((y + N / 2) % N, (x + N / 2) % N) = spec.at<float>(y, x);
    const int size = static_cast<int>(std::lround(s.sizePx));
    const int K = 2 * size + 1;
    // The pattern's useful part: the central (N/2 + 1)² region, centred on the zero frequency at
    // N/2 (odd, so that its centre maps onto the kernel's centre), scaled to the kernel.
    cv::Mat centre = shifted(cv::Rect(N / 4, N / 4, N / 2 + 1, N / 2 + 1)).clone(), kernel;
    cv::resize(centre, kernel, cv::Size(K, K), 0, 0, cv::INTER_AREA);
    for (int y = size - 1; y <= size + 1; ++y)
        for (int x = size - 1; x <= size + 1; ++x) kernel.at<float>(y, x) = 0.0f;
    const double sum = cv::sum(kernel)[0];
    if (sum > 0) kernel /= sum;
    Image out(K, K, 1, PixelType::Float);
    for (int y = 0; y < K; ++y)
        for (int x = 0; x < K; ++x) out.row<float>(y)[x] = kernel.at<float>(y, x);
    return out;
}

void addStarburst(ConstImageView light, const Starburst& s, ImageView out) {
    if (!s.enabled || s.strength <= 0) return;
    Image k = starburstKernel(s);
    cv::Mat src = toMat(light), dst;
    cv::filter2D(src, dst, CV_32F, toMat(k.view()), cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
    for (int y = 0; y < out.height(); ++y) {
        float* o = out.row<float>(y);
        const float* d = dst.ptr<float>(y);
        for (int x = 0; x < out.width() * 3; ++x) o[x] += s.strength * d[x];
    }
}

}  // namespace tl::lightpaint
