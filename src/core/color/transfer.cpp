#include "core/color/transfer.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "core/parallel.h"

namespace tl {

std::string colorSpaceName(const ColorSpace& cs) {
    switch (cs.transfer) {
        case Transfer::Linear: return "linear";
        case Transfer::SRGB: return "srgb";
        case Transfer::Rec709: return "rec709";
        case Transfer::Gamma: {
            char buf[32];
            std::snprintf(buf, sizeof buf, "gamma%g", cs.gamma);
            return buf;
        }
    }
    return "srgb";
}

std::optional<ColorSpace> parseColorSpace(const std::string& name) {
    if (name == "linear") return ColorSpace::linear();
    if (name == "srgb") return ColorSpace::srgb();
    if (name == "rec709") return ColorSpace::rec709();
    if (name.rfind("gamma", 0) == 0 && name.size() > 5) {
        char* end = nullptr;
        float g = std::strtof(name.c_str() + 5, &end);
        if (end && *end == '\0' && g > 0.f && g < 10.f) return ColorSpace::power(g);
    }
    return std::nullopt;
}

ColorSpace defaultColorSpaceForPath(const std::string& path) {
    auto dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == "exr" || ext == "hdr") return ColorSpace::linear();
    return ColorSpace::srgb();
}

namespace {
template <class F>
float symmetric(float v, F f) { return v < 0 ? -f(-v) : f(v); }
}  // namespace

float srgbToLinear(float v) {
    return symmetric(v, [](float x) {
        return x <= 0.04045f ? x / 12.92f : std::pow((x + 0.055f) / 1.055f, 2.4f);
    });
}
float linearToSrgb(float l) {
    return symmetric(l, [](float x) {
        return x <= 0.0031308f ? x * 12.92f : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
    });
}
float rec709ToLinear(float v) {
    return symmetric(v, [](float x) {
        return x < 0.081f ? x / 4.5f : std::pow((x + 0.099f) / 1.099f, 1.0f / 0.45f);
    });
}
float linearToRec709(float l) {
    return symmetric(l, [](float x) { return x < 0.018f ? 4.5f * x : 1.099f * std::pow(x, 0.45f) - 0.099f; });
}
float toLinear(float v, const ColorSpace& cs) {
    switch (cs.transfer) {
        case Transfer::Linear: return v;
        case Transfer::SRGB: return srgbToLinear(v);
        case Transfer::Rec709: return rec709ToLinear(v);
        case Transfer::Gamma: return symmetric(v, [&](float x) { return std::pow(x, cs.gamma); });
    }
    return v;
}
float fromLinear(float l, const ColorSpace& cs) {
    switch (cs.transfer) {
        case Transfer::Linear: return l;
        case Transfer::SRGB: return linearToSrgb(l);
        case Transfer::Rec709: return linearToRec709(l);
        case Transfer::Gamma: return symmetric(l, [&](float x) { return std::pow(x, 1.0f / cs.gamma); });
    }
    return l;
}

namespace {
bool hasAlpha(int channels) { return channels == 2 || channels == 4; }

// Integer inputs go through a lookup table: 256 or 65536 entries, built once per call.
template <class T>
void decodeIntegerRows(ConstImageView src, ImageView dst, const ColorSpace& cs) {
    constexpr int kLevels = std::is_same_v<T, std::uint8_t> ? 256 : 65536;
    std::vector<float> lut(kLevels);
    for (int i = 0; i < kLevels; ++i) lut[i] = toLinear(i / float(kLevels - 1), cs);
    int ch = src.channels();
    bool alpha = hasAlpha(ch);
    parallelFor(src.height(), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const T* s = src.row<T>(y);
            float* d = dst.row<float>(y);
            for (int x = 0; x < src.width(); ++x)
                for (int c = 0; c < ch; ++c) {
                    T v = s[x * ch + c];
                    d[x * ch + c] = (alpha && c == ch - 1) ? v / float(kLevels - 1) : lut[v];
                }
        }
    });
}
}  // namespace

Image toLinearFloat(ConstImageView src, const ColorSpace& cs) {
    if (src.type() == PixelType::U8) {
        Image out(src.width(), src.height(), src.channels(), PixelType::Float);
        decodeIntegerRows<std::uint8_t>(src, out.view(), cs);
        return out;
    }
    if (src.type() == PixelType::U16) {
        Image out(src.width(), src.height(), src.channels(), PixelType::Float);
        decodeIntegerRows<std::uint16_t>(src, out.view(), cs);
        return out;
    }
    Image out = convert(src, PixelType::Float);
    if (cs.transfer == Transfer::Linear) return out;
    int ch = out.channels();
    bool alpha = hasAlpha(ch);
    ImageView v = out.view();
    parallelFor(out.height(), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* d = v.row<float>(y);
            for (int x = 0; x < v.width(); ++x)
                for (int c = 0; c < ch - (alpha ? 1 : 0); ++c) d[x * ch + c] = toLinear(d[x * ch + c], cs);
        }
    });
    return out;
}

void encodeInPlace(ImageView img, const ColorSpace& cs) {
    if (cs.transfer == Transfer::Linear) return;
    int ch = img.channels();
    bool alpha = hasAlpha(ch);
    parallelFor(img.height(), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* d = img.row<float>(y);
            for (int x = 0; x < img.width(); ++x)
                for (int c = 0; c < ch - (alpha ? 1 : 0); ++c) d[x * ch + c] = fromLinear(d[x * ch + c], cs);
        }
    });
}

}  // namespace tl
