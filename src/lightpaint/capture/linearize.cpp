#include "lightpaint/capture/linearize.h"

#include <array>
#include <cmath>

#include "core/parallel.h"

namespace tl::lightpaint {

float Linearization::apply(float v) const {
    const float x = v / white;
    return x <= 0.0f ? 0.0f : std::pow(x, gamma);
}

Linearization fitLinearization(const ColorSpace& response) {
    double num = 0.0, den = 0.0;
    for (int k = 5; k <= 100; ++k) {
        const double v = k / 100.0;
        const double l = std::max(1e-12, static_cast<double>(toLinear(static_cast<float>(v), response)));
        num += std::log(l) * std::log(v);
        den += std::log(v) * std::log(v);
    }
    Linearization lin;
    // v = 1 has log 0 and adds nothing; den > 0 from the other samples.
    lin.gamma = static_cast<float>(num / den);
    if (response.transfer == Transfer::Linear) lin.gamma = 1.0f;
    lin.white = 1.0f;
    return lin;
}

namespace {

template <class T>
float norm(T v) {
    if constexpr (std::is_same_v<T, std::uint8_t>) return v / 255.0f;
    else if constexpr (std::is_same_v<T, std::uint16_t>) return v / 65535.0f;
    else return static_cast<float>(v);
}

template <class T, class F>
void toRgb(ConstImageView in, Image& out, F f) {
    const int c = in.channels();
    parallelFor(in.height(), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const T* s = in.row<T>(y);
            float* d = out.row<float>(y);
            for (int x = 0; x < in.width(); ++x) {
                const T* p = s + x * c;
                if (c >= 3) {
                    d[3 * x] = f(norm(p[0]));
                    d[3 * x + 1] = f(norm(p[1]));
                    d[3 * x + 2] = f(norm(p[2]));
                } else {
                    d[3 * x] = d[3 * x + 1] = d[3 * x + 2] = f(norm(p[0]));
                }
            }
        }
    });
}

template <class F>
Image convertRgb(ConstImageView in, F f) {
    Image out = Image::uninitialized({in.width(), in.height(), 3, PixelType::Float});
    switch (in.type()) {
        case PixelType::U8: {
            // 256-entry table: one pow per code value, not per sample.
            std::array<float, 256> lut;
            for (int i = 0; i < 256; ++i) lut[i] = f(i / 255.0f);
            const int c = in.channels();
            parallelFor(in.height(), [&](int y0, int y1) {
                for (int y = y0; y < y1; ++y) {
                    const std::uint8_t* s = in.row<std::uint8_t>(y);
                    float* d = out.row<float>(y);
                    for (int x = 0; x < in.width(); ++x) {
                        const std::uint8_t* p = s + x * c;
                        d[3 * x] = lut[p[0]];
                        d[3 * x + 1] = lut[p[c >= 3 ? 1 : 0]];
                        d[3 * x + 2] = lut[p[c >= 3 ? 2 : 0]];
                    }
                }
            });
            break;
        }
        case PixelType::U16: toRgb<std::uint16_t>(in, out, f); break;
        case PixelType::Half: toRgb<half>(in, out, f); break;
        case PixelType::Float: toRgb<float>(in, out, f); break;
    }
    return out;
}

}  // namespace

Image linearizeFrame(ConstImageView encoded, const Linearization& lin) {
    return convertRgb(encoded, [lin](float v) { return lin.apply(v); });
}

Image encodedRgb(ConstImageView encoded) {
    return convertRgb(encoded, [](float v) { return v; });
}

}  // namespace tl::lightpaint
