#pragma once
// A brick wall as an exact function of the point: bricks of 24 × 12 px with 2-px mortar, every
// other course offset by half a brick, each brick its own shade, a fine grain over everything.
// Structure (straight mortar lines, a period) that a fill must continue, not smear: the fills'
// ground truth.
#include <cmath>
#include <cstdint>

namespace tl::test {

inline void brickColour(float x, float y, float* rgb) {
    const int course = int(std::floor(y / 12.0f));
    const float shift = (course & 1) ? 12.0f : 0.0f;
    const float u = x + shift;
    const int brick = int(std::floor(u / 24.0f));
    const float fx = u - 24.0f * brick, fy = y - 12.0f * course;
    const float grain = 0.92f + 0.08f * std::sin(0.9f * x + 1.7f * std::sin(0.4f * y)) * std::cos(0.6f * y);
    if (fx < 2.0f || fy < 2.0f) {
        rgb[0] = 0.55f * grain;
        rgb[1] = 0.53f * grain;
        rgb[2] = 0.5f * grain;
        return;
    }
    const std::uint32_t h = std::uint32_t(brick) * 73856093u ^ std::uint32_t(course) * 19349663u;
    const float shade = float(h % 1000u) / 1000.0f;
    rgb[0] = (0.35f + 0.2f * shade) * grain;
    rgb[1] = (0.12f + 0.06f * shade) * grain;
    rgb[2] = (0.08f + 0.04f * shade) * grain;
}

}  // namespace tl::test
