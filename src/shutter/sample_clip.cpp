#include "shutter/sample_clip.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace tl::shutter {

namespace {
constexpr double kPi = 3.14159265358979323846;

void background(int x, int y, const ShutterClipParams& p, float rgb[3]) {
    double u = (x + 0.5) / p.width, v = (y + 0.5) / p.height;
    double check = ((x / 16 + y / 16) % 2) ? 0.8 : 1.0;
    rgb[0] = static_cast<float>((0.08 + 0.25 * u) * check);
    rgb[1] = static_cast<float>((0.10 + 0.20 * v) * check);
    rgb[2] = static_cast<float>((0.22 - 0.12 * u * v) * check);
}

struct Objects {
    double discX, discY, squareX, squareY, barX, barY;
};

Objects at(const ShutterClipParams& p, double t) {
    double s = t / std::max(1, p.frames);  // 0 … 1 over the clip
    Objects o;
    o.discX = -20 + (p.width + 40) * s;        // fast: the whole width
    o.discY = p.height * 0.27;
    o.squareX = p.width * (0.15 + 0.2 * s);    // slow
    o.squareY = p.height * 0.72;
    o.barX = p.width * 0.82;
    o.barY = p.height * (0.1 + 0.8 * (0.5 - 0.5 * std::cos(kPi * s)));  // medium, easing
    return o;
}
}  // namespace

Image renderShutterClipFrame(const ShutterClipParams& p, int frame) {
    Image img(p.width, p.height, 3, PixelType::Float);
    const int n = std::max(1, p.subframes);
    std::vector<Objects> obj;
    for (int s = 0; s < n; ++s) obj.push_back(at(p, frame + double(s) / n));
    ImageView v = img.view();
    parallelFor(p.height, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* row = v.row<float>(y);
            for (int x = 0; x < p.width; ++x) {
                float bg[3];
                background(x, y, p, bg);
                double acc[3] = {0, 0, 0};
                const double px = x + 0.5, py = y + 0.5;
                for (const auto& o : obj) {
                    double c[3] = {bg[0], bg[1], bg[2]};
                    double d = std::hypot(px - o.discX, py - o.discY);
                    double a = std::clamp(12.5 - d, 0.0, 1.0);  // disc r = 12
                    for (int k = 0; k < 3; ++k) c[k] = a * (k == 0 ? 3.0 : k == 1 ? 2.4 : 0.8) + (1 - a) * c[k];
                    double sx = std::clamp(10.5 - std::abs(px - o.squareX), 0.0, 1.0), sy = std::clamp(10.5 - std::abs(py - o.squareY), 0.0, 1.0);
                    a = sx * sy;
                    for (int k = 0; k < 3; ++k) c[k] = a * (k == 0 ? 0.3 : k == 1 ? 1.6 : 0.5) + (1 - a) * c[k];
                    double bx = std::clamp(4.5 - std::abs(px - o.barX), 0.0, 1.0), by = std::clamp(16.5 - std::abs(py - o.barY), 0.0, 1.0);
                    a = bx * by;
                    for (int k = 0; k < 3; ++k) c[k] = a * (k == 2 ? 2.0 : 0.6) + (1 - a) * c[k];
                    for (int k = 0; k < 3; ++k) acc[k] += c[k];
                }
                for (int k = 0; k < 3; ++k) row[x * 3 + k] = static_cast<float>(acc[k] / n);
            }
        }
    });
    return img;
}

}  // namespace tl::shutter
