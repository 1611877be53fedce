#include "mix/sample_clip.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace tl::mix {

namespace {
constexpr double kPi = 3.14159265358979323846;

/// Static background: smooth colour gradients times a soft checker, all in 0.05…0.6.
void background(int x, int y, const SampleClipParams& p, float rgb[3]) {
    double u = (x + 0.5) / p.width, v = (y + 0.5) / p.height;
    double check = 0.75 + 0.25 * std::sin(2 * kPi * x / 24.0) * std::sin(2 * kPi * y / 24.0);
    rgb[0] = static_cast<float>((0.1 + 0.4 * u) * check);
    rgb[1] = static_cast<float>((0.1 + 0.3 * v) * check);
    rgb[2] = static_cast<float>((0.35 - 0.25 * u * v) * check);
}

/// Disc centre at time t (frames): one turn of a circle over the clip.
void discCentre(const SampleClipParams& p, double t, double& cx, double& cy) {
    double a = 2 * kPi * t / std::max(1, p.frames);
    cx = p.width * 0.5 + p.width * 0.3 * std::cos(a);
    cy = p.height * 0.5 + p.height * 0.3 * std::sin(a);
}
}  // namespace

Image renderSampleFrame(const SampleClipParams& p, double frame, int subframes) {
    Image img(p.width, p.height, 3, PixelType::Float);
    int n = std::max(1, subframes);
    std::vector<double> cxs(n), cys(n);
    for (int s = 0; s < n; ++s) discCentre(p, frame + (n > 1 ? double(s) / n : 0.0), cxs[s], cys[s]);
    ImageView v = img.view();
    parallelFor(p.height, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* row = v.row<float>(y);
            for (int x = 0; x < p.width; ++x) {
                float bg[3];
                background(x, y, p, bg);
                double acc[3] = {0, 0, 0};
                for (int s = 0; s < n; ++s) {
                    // Anti-aliased edge: coverage ramps over one pixel at the radius.
                    double d = std::hypot(x + 0.5 - cxs[s], y + 0.5 - cys[s]);
                    double cover = std::clamp(p.discRadius + 0.5 - d, 0.0, 1.0);
                    for (int c = 0; c < 3; ++c) {
                        double disc = p.discValue * (c == 0 ? 1.0 : c == 1 ? 0.85 : 0.6);
                        acc[c] += cover * disc + (1 - cover) * bg[c];
                    }
                }
                for (int c = 0; c < 3; ++c) row[x * 3 + c] = static_cast<float>(acc[c] / n);
            }
        }
    });
    return img;
}

}  // namespace tl::mix
