#pragma once
// Transfer functions between encoded values and linear light, and the colour-space tag every
// input in a document carries. Conversion to the linear working space (float, scene-linear,
// Rec.709 primaries) happens once, at read; outputs are encoded for their format.
//
//   sRGB (IEC 61966-2-1):  L = V/12.92 for V ≤ 0.04045, else ((V+0.055)/1.055)^2.4
//   Rec.709 (BT.709 OETF): V = 4.5 L for L < 0.018, else 1.099 L^0.45 − 0.099 (inverted exactly)
//   gamma γ:               L = V^γ
//   linear:                L = V
// Negative values pass through sign-symmetrically; values above 1 follow the curve (HDR).
#include <optional>
#include <string>

#include "core/image/image.h"

namespace tl {

enum class Transfer { Linear, SRGB, Rec709, Gamma };

struct ColorSpace {
    Transfer transfer = Transfer::SRGB;
    float gamma = 2.2f;  // used by Transfer::Gamma

    bool operator==(const ColorSpace&) const = default;
    static ColorSpace linear() { return {Transfer::Linear, 1.0f}; }
    static ColorSpace srgb() { return {Transfer::SRGB, 2.2f}; }
    static ColorSpace rec709() { return {Transfer::Rec709, 2.2f}; }
    static ColorSpace power(float g) { return {Transfer::Gamma, g}; }
};

/// Document names: "linear", "srgb", "rec709", "gamma2.2" (any positive number after "gamma").
std::string colorSpaceName(const ColorSpace& cs);
std::optional<ColorSpace> parseColorSpace(const std::string& name);

/// The usual space of a file: EXR/HDR are linear, everything else sRGB.
ColorSpace defaultColorSpaceForPath(const std::string& path);

float srgbToLinear(float v);
float linearToSrgb(float l);
float rec709ToLinear(float v);
float linearToRec709(float l);
float toLinear(float v, const ColorSpace& cs);
float fromLinear(float l, const ColorSpace& cs);

/// Decode any image to linear float (same channel count); alpha (channels 2 and 4) is not
/// transformed. Integers are normalized first (0…1).
Image toLinearFloat(ConstImageView src, const ColorSpace& cs);

/// Encode linear values for a target space in place (float images), alpha untouched.
void encodeInPlace(ImageView floatImage, const ColorSpace& cs);

}  // namespace tl
