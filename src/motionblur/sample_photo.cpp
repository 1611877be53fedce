#include "motionblur/sample_photo.h"

#include <cmath>

#include "core/parallel.h"

namespace tl::motionblur {

namespace {

struct Rgb {
    float r, g, b;
};

/// The scene's colour at (x, y) in the 640 × 360 frame.
Rgb scene(float x, float y) {
    auto disc = [](float x, float y, float cx, float cy, float r) { return (x - cx) * (x - cx) + (y - cy) * (y - cy) < r * r; };
    // Ball (nearest).
    if (disc(x, y, 372, 262, 40)) {
        float shade = 0.75f + 0.25f * std::sin(0.25f * (x + y));
        return {0.85f * shade, 0.62f * shade, 0.04f};
    }
    // Car: wheels, headlight, body, cabin.
    if (disc(x, y, 190, 268, 20) || disc(x, y, 330, 268, 20)) return {0.015f, 0.015f, 0.02f};
    if (disc(x, y, 386, 230, 7)) return {1.0f, 1.0f, 1.0f};
    if (x >= 150 && x < 392 && y >= 205 && y < 268) {
        float stripe = (static_cast<int>(x / 12) % 2) ? 0.05f : 0.0f;
        return {0.55f + stripe, 0.03f, 0.03f};
    }
    if (x >= 195 && x < 330 && y >= 168 && y < 205) {
        if (x >= 210 && x < 315 && y >= 176 && y < 200) return {0.12f, 0.2f, 0.3f};  // windows
        return {0.42f, 0.02f, 0.02f};
    }
    // Background: sky above the horizon, a textured street below.
    const float horizon = 190;
    if (y < horizon) {
        float t = y / horizon;
        float cloud = 0.08f * std::sin(0.05f * x + 0.3f * std::sin(0.11f * y)) * std::sin(0.07f * y);
        return {0.18f + 0.3f * t + cloud, 0.35f + 0.3f * t + cloud, 0.8f + 0.1f * t + cloud};
    }
    float tex = 0.5f + 0.5f * std::sin(0.9f * x + 2.0f * std::sin(0.23f * y)) * std::cos(0.37f * y);
    float lane = (std::fmod(x, 80.0f) < 40 && y > 300 && y < 306) ? 0.6f : 0.0f;
    return {0.16f + 0.12f * tex + lane, 0.22f + 0.1f * tex + lane, 0.1f + 0.06f * tex + lane};
}

}  // namespace

Image renderSamplePhoto(int width, int height) {
    Image out(width, height, 3, PixelType::Float);
    float sx = 640.0f / width, sy = 360.0f / height;
    parallelFor(height, [&](int b, int e) {
        for (int y = b; y < e; ++y) {
            float* row = out.row<float>(y);
            for (int x = 0; x < width; ++x) {
                float acc[3] = {0, 0, 0};
                for (int j = 0; j < 4; ++j)
                    for (int i = 0; i < 4; ++i) {
                        Rgb c = scene((x + (i + 0.5f) / 4) * sx, (y + (j + 0.5f) / 4) * sy);
                        acc[0] += c.r;
                        acc[1] += c.g;
                        acc[2] += c.b;
                    }
                for (int c = 0; c < 3; ++c) row[3 * x + c] = acc[c] / 16.0f;
            }
        }
    });
    return out;
}

}  // namespace tl::motionblur
