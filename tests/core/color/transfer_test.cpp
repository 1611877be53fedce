#include "core/color/transfer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tl {

TEST(Transfer, SrgbKnownValues) {
    EXPECT_NEAR(srgbToLinear(0.5f), 0.214041f, 1e-5f);
    EXPECT_NEAR(srgbToLinear(0.04045f), 0.04045f / 12.92f, 1e-7f);
    EXPECT_FLOAT_EQ(srgbToLinear(1.0f), 1.0f);
    EXPECT_NEAR(linearToSrgb(0.18f), 0.461356f, 1e-5f);
}

TEST(Transfer, Rec709KnownValues) {
    EXPECT_NEAR(linearToRec709(0.18f), 0.409008f, 1e-5f);
    EXPECT_NEAR(linearToRec709(0.01f), 0.045f, 1e-7f);
}

TEST(Transfer, EveryCurveRoundTrips) {
    for (ColorSpace cs : {ColorSpace::srgb(), ColorSpace::rec709(), ColorSpace::power(2.2f), ColorSpace::linear()})
        for (float v = -0.5f; v <= 4.0f; v += 0.01f)
            EXPECT_NEAR(fromLinear(toLinear(v, cs), cs), v, 2e-5f * std::max(1.f, std::fabs(v))) << colorSpaceName(cs);
}

TEST(Transfer, ValuesAboveOneFollowTheCurve) {
    EXPECT_NEAR(srgbToLinear(2.0f), std::pow((2.0f + 0.055f) / 1.055f, 2.4f), 1e-5f);
    EXPECT_GT(srgbToLinear(2.0f), 1.0f);
}

TEST(Transfer, NamesParseBack) {
    for (ColorSpace cs : {ColorSpace::srgb(), ColorSpace::rec709(), ColorSpace::power(1.8f), ColorSpace::linear()})
        EXPECT_EQ(parseColorSpace(colorSpaceName(cs)), cs);
    EXPECT_FALSE(parseColorSpace("gamma"));
    EXPECT_FALSE(parseColorSpace("gamma-1"));
    EXPECT_FALSE(parseColorSpace("adobe"));
}

TEST(Transfer, U8ImageDecodesThroughLutAndKeepsAlphaLinear) {
    Image img(2, 1, 4, PixelType::U8);
    for (int c = 0; c < 4; ++c) img.at<std::uint8_t>(1, 0, c) = 128;
    Image lin = toLinearFloat(img.view(), ColorSpace::srgb());
    EXPECT_NEAR(lin.at<float>(1, 0, 0), srgbToLinear(128 / 255.f), 1e-6f);
    EXPECT_FLOAT_EQ(lin.at<float>(1, 0, 3), 128 / 255.f);
    encodeInPlace(lin.view(), ColorSpace::srgb());
    EXPECT_NEAR(lin.at<float>(1, 0, 0), 128 / 255.f, 1e-5f);
}

TEST(Transfer, DefaultSpaceByExtension) {
    EXPECT_EQ(defaultColorSpaceForPath("a/b.EXR"), ColorSpace::linear());
    EXPECT_EQ(defaultColorSpaceForPath("x.hdr"), ColorSpace::linear());
    EXPECT_EQ(defaultColorSpaceForPath("x.png"), ColorSpace::srgb());
}

}  // namespace tl
