#include "motionblur/effects.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/parallel.h"

namespace tl::motionblur {

float hdrExpand(float x, float t, float T) {
    if (!(x > t)) return x;
    return t * std::pow(1.0f + (x - t) / (1.0f - t), T);
}

Image linearizeWithHdr(ConstImageView encoded, const ColorSpace& cs, std::span<const HdrBox> boxes) {
    const int W = encoded.width(), H = encoded.height(), C = encoded.channels();
    Image out = Image::uninitialized({W, H, 3, PixelType::Float});
    std::vector<std::vector<HdrBox>> rowBoxes(H);
    for (const HdrBox& b : boxes)
        for (int y = std::max(b.rect.y0, 0); y < std::min(b.rect.y1, H); ++y) rowBoxes[y].push_back(b);
    // Integer photos decode through a table (one pow per code value, not per sample).
    std::vector<float> lut;
    if (encoded.type() == PixelType::U8 || encoded.type() == PixelType::U16) {
        int n = encoded.type() == PixelType::U8 ? 256 : 65536;
        lut.resize(n);
        for (int i = 0; i < n; ++i) lut[i] = toLinear(float(i) / float(n - 1), cs);
    }
    parallelFor(H, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* d = out.row<float>(y);
            const std::uint8_t* r8 = encoded.type() == PixelType::U8 ? encoded.row<std::uint8_t>(y) : nullptr;
            const std::uint16_t* r16 = encoded.type() == PixelType::U16 ? encoded.row<std::uint16_t>(y) : nullptr;
            for (int x = 0; x < W; ++x)
                for (int c = 0; c < 3; ++c) {
                    int ch = x * C + (C >= 3 ? c : 0);
                    float e, l;
                    if (r8) {
                        e = r8[ch] / 255.0f;
                        l = lut[r8[ch]];
                    } else if (r16) {
                        e = r16[ch] / 65535.0f;
                        l = lut[r16[ch]];
                    } else {
                        e = sampleAsFloat(encoded, x, y, C >= 3 ? c : 0);
                        l = toLinear(e, cs);
                    }
                    for (const HdrBox& b : rowBoxes[y])
                        if (x >= b.rect.x0 && x < b.rect.x1 && e > b.t) {
                            l *= hdrExpand(e, b.t, b.T) / e;
                            break;
                        }
                    d[x * 3 + c] = l;
                }
        }
    });
    return out;
}

namespace {

Kernel pointKernel(glm::vec2 q, const PsfParams& p) {
    glm::vec2 one[1] = {q};
    return psfFromPath(one, p);
}

}  // namespace

std::array<Kernel, 3> harrisKernels(std::span<const glm::vec2> traj, const PsfParams& p) {
    if (traj.empty()) return {Kernel{}, Kernel{}, Kernel{}};
    float L = polylineLength(traj);
    glm::vec2 mid = pointAtLength(traj, 0.5f * L);
    Polyline first = subPolyline(traj, 0.0f, 0.5f * L), second = subPolyline(traj, 0.5f * L, L);
    return {psfFromPath(first, p), pointKernel(mid, p), psfFromPath(second, p)};
}

glm::vec2 reflectVector(glm::vec2 v, const Axis& axis) {
    glm::vec2 u = axis.b - axis.a;
    float n = std::hypot(u.x, u.y);
    if (n == 0.0f) return v;
    u /= n;
    return 2.0f * (v.x * u.x + v.y * u.y) * u - v;
}

glm::vec2 reflectPoint(glm::vec2 p, const Axis& axis) { return axis.a + reflectVector(p - axis.a, axis); }

}  // namespace tl::motionblur
