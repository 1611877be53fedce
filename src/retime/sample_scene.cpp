#include "retime/sample_scene.h"

#include <cmath>

namespace tl::retime {

namespace {

float hash(int x, int y, int seed) {
    std::uint32_t h = std::uint32_t(x) * 374761393u + std::uint32_t(y) * 668265263u + std::uint32_t(seed) * 2246822519u;
    h = (h ^ (h >> 13)) * 1274126177u;
    return float((h ^ (h >> 16)) & 0xffffu) / 65535.0f;
}

/// Smooth value noise (bilinear over a lattice of `cell` px): a texture flow can track.
float valueNoise(float x, float y, float cell, int seed) {
    const float fx = x / cell, fy = y / cell;
    const int ix = int(std::floor(fx)), iy = int(std::floor(fy));
    const float u = fx - ix, v = fy - iy;
    const float a = hash(ix, iy, seed), b = hash(ix + 1, iy, seed), c = hash(ix, iy + 1, seed), d = hash(ix + 1, iy + 1, seed);
    return (a * (1 - u) + b * u) * (1 - v) + (c * (1 - u) + d * u) * v;
}

void background(float wx, float wy, float* rgb) {
    const float n = 0.6f * valueNoise(wx, wy, 9.0f, 1) + 0.4f * valueNoise(wx, wy, 3.5f, 2);
    const float stripe = 0.5f + 0.5f * std::sin(0.09f * wx + 0.05f * wy);
    // Tiles of hashed brightness with sharp corners: features a camera-motion estimate can match.
    const int tx = int(std::floor(wx / 14.0f)), ty = int(std::floor(wy / 14.0f));
    const float tile = hash(tx, ty, 5);
    rgb[0] = 0.04f + 0.2f * n + 0.25f * tile;
    rgb[1] = 0.10f + 0.2f * stripe * n + 0.08f * n + 0.2f * tile;
    rgb[2] = 0.16f + 0.25f * n + 0.15f * tile;
}

}  // namespace

glm::vec2 sampleObjectA(const SampleSceneParams& p, double t) {
    const float u = float(t / std::max(1, p.frames - 1));
    return {float(0.15 * p.width) + u * 0.7f * p.width, 0.52f * p.height + 6.0f * std::sin(float(t) * 0.3f)};
}

glm::vec2 sampleObjectB(const SampleSceneParams& p, double t) {
    const float u = float(t / std::max(1, p.frames - 1));
    return {float(0.85 * p.width) - u * 0.7f * p.width, 0.45f * p.height};
}

SampleFrame renderSampleScene(const SampleSceneParams& p, double t, double tA, double tB, bool showA, bool showB) {
    SampleFrame f{Image(p.width, p.height, 3, PixelType::Float), Image(p.width, p.height, 1, PixelType::U8),
                  Image(p.width, p.height, 1, PixelType::U8)};
    const float pan = float(p.panPxPerFrame * t);
    // Objects move in world coordinates; the camera offset applies to everything.
    const glm::vec2 a = sampleObjectA(p, tA), b = sampleObjectB(p, tB);
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            const float px = x + 0.5f, py = y + 0.5f;
            const float wx = px + pan, wy = py;  // world position of the pixel
            float rgb[3];
            const float dax = wx - a.x, day = wy - a.y;
            const bool inA = showA && dax * dax + day * day <= kSampleDiscRadius * kSampleDiscRadius;
            const float dbx = wx - b.x, dby = wy - b.y;
            const bool inB = showB && std::abs(dbx) <= kSampleSquareHalf && std::abs(dby) <= kSampleSquareHalf;
            if (inA) {  // texture fixed to the object: it moves with it
                const float n = valueNoise(dax + 40, day + 40, 4.0f, 3);
                rgb[0] = 0.55f + 0.35f * n;
                rgb[1] = 0.25f + 0.2f * n;
                rgb[2] = 0.05f + 0.05f * n;
                f.maskA.at<std::uint8_t>(x, y) = 255;
            } else if (inB) {
                const float n = valueNoise(dbx + 40, dby + 40, 5.0f, 4);
                const float check = (int(std::floor((dbx + 40) / 8)) + int(std::floor((dby + 40) / 8))) % 2 ? 1.f : 0.f;
                rgb[0] = 0.1f + 0.1f * n;
                rgb[1] = 0.45f + 0.3f * n * check + 0.1f * n;
                rgb[2] = 0.15f + 0.1f * check;
                f.maskB.at<std::uint8_t>(x, y) = 255;
            } else {
                background(wx, wy, rgb);
            }
            for (int c = 0; c < 3; ++c) f.colour.at<float>(x, y, c) = rgb[c];
        }
    return f;
}

}  // namespace tl::retime
