#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/io/image_io.h"
#include "motionblur/fields.h"
#include "motionblur/render.h"
#include "support/test_support.h"

namespace tl::motionblur {

namespace {

const JsonLocation kAt{"test.json", ""};

Image smoothTexture(int W, int H) {
    Image img(W, H, 3, PixelType::Float);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            img.at<float>(x, y, 0) = 0.5f + 0.3f * std::sin(0.21f * x) * std::cos(0.13f * y);
            img.at<float>(x, y, 1) = 0.4f + 0.25f * std::sin(0.09f * x + 0.17f * y);
            img.at<float>(x, y, 2) = 0.3f + 0.2f * std::cos(0.27f * y);
        }
    return img;
}

Image renderDoc(const MotionBlurDocument& d, const Image& photo) {
    SilentProgress progress;
    auto out = renderPhoto(d, photo.view(), ColorSpace::linear(), {}, kAt, progress);
    EXPECT_TRUE(out.ok()) << (out.ok() ? "" : out.error().message);
    return out.ok() ? std::move(*out) : Image();
}

double channelPsnr(const Image& a, const Image& b, int c, glm::vec2 centre, float r0, float r1) {
    double se = 0;
    long n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            float r = std::hypot(x + 0.5f - centre.x, y + 0.5f - centre.y);
            if (r < r0 || r > r1) continue;
            double d = double(a.at<float>(x, y, c)) - b.at<float>(x, y, c);
            se += d * d;
            ++n;
        }
    return 10.0 * std::log10(1.0 / (se / n));
}

double channelVariance(const Image& a, int c, glm::vec2 centre, float r0, float r1) {
    double s = 0, s2 = 0;
    long n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            float r = std::hypot(x + 0.5f - centre.x, y + 0.5f - centre.y);
            if (r < r0 || r > r1) continue;
            double v = a.at<float>(x, y, c);
            s += v;
            s2 += v * v;
            ++n;
        }
    return s2 / n - (s / n) * (s / n);
}

}  // namespace

TEST(MotionField, OneAnnotationDiffusesToAConstantField) {
    FieldAnnotation a;
    a.from = {40, 60};
    a.to = {64, 70};
    SilentProgress progress;
    auto f = diffuseMotionField(160, 120, std::span<const FieldAnnotation>(&a, 1), {}, progress);
    ASSERT_TRUE(f.ok());
    for (auto [x, y] : {std::pair{0, 0}, {159, 119}, {80, 10}, {52, 65}}) {
        EXPECT_NEAR(f->at<float>(x, y, 0), 24.0f, 1e-3f);
        EXPECT_NEAR(f->at<float>(x, y, 1), 10.0f, 1e-3f);
    }
}

TEST(MotionField, ASingleAnnotationReproducesTheUniformBlur) {
    // The background given a field from one 24 px annotation against the same motion as a
    // vector: the field walk (25 equal samples) and the fspecial kernel (23 full and two half
    // taps) differ only at the ends.
    Image photo = smoothTexture(160, 120);
    MotionBlurDocument uniform;
    uniform.background.motion.type = MotionType::Vector;
    uniform.background.motion.vector = {24, 0};
    MotionBlurDocument field;
    field.background.motion.type = MotionType::Field;
    field.background.motion.segments.push_back(FieldSegment{{40, 60}, {64, 60}});
    for (Integration integ : {Integration::Straight, Integration::Streamline}) {
        field.background.motion.integration = integ;
        Image a = renderDoc(uniform, photo), b = renderDoc(field, photo);
        ASSERT_FALSE(a.empty() || b.empty());
        double p = test::psnr(a.view(), b.view());
        double moved = test::psnr(a.view(), photo.view());
        std::printf("single annotation vs uniform: %.2f dB (the blur itself changes the photo by %.2f dB)\n", p, moved);
        EXPECT_GT(p, 40.0);
        EXPECT_GT(p, moved + 15.0);
    }
}

TEST(MotionField, ShortMotionsLeaveThePixelUnchanged) {
    Image photo = smoothTexture(64, 48);
    Image field(64, 48, 2, PixelType::Float);
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) field.at<float>(x, y, 0) = 0.9f;
    Image out(64, 48, 3, PixelType::Float);
    integrateField(photo.view(), field.view(), {}, out.view());
    EXPECT_TRUE(identical(out.view(), photo.view()));
}

TEST(MotionField, SpinAnnotationsBlurAlongCircles) {
    // Rings in red (constant along circles) and spokes in green (constant along radii). Sixteen
    // tangent annotations around the centre, each bound to a small brushed dab on the circle,
    // diffuse to a spin: the streamline walk keeps the rings and smears the spokes; the text's
    // straight walk follows tangents off the circle.
    const int W = 200, H = 200;
    glm::vec2 c(100, 100);
    Image photo(W, H, 3, PixelType::Float);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            float dx = x + 0.5f - c.x, dy = y + 0.5f - c.y;
            float r = std::hypot(dx, dy), th = std::atan2(dy, dx);
            photo.at<float>(x, y, 0) = 0.5f + 0.4f * std::sin(r * 0.6f);
            photo.at<float>(x, y, 1) = 0.5f + 0.4f * std::sin(12.0f * th);
            photo.at<float>(x, y, 2) = 0.3f;
        }
    MotionBlurDocument d;
    d.background.motion.type = MotionType::Field;
    const float R = 60, L = 30;
    for (int i = 0; i < 16; ++i) {
        float th = i * std::numbers::pi_v<float> / 8;
        glm::vec2 p = c + R * glm::vec2(std::cos(th), std::sin(th));
        glm::vec2 t(-std::sin(th), std::cos(th));
        glm::vec2 a = p - 0.5f * L * t, b = p + 0.5f * L * t;
        FieldSegment seg{{a.x, a.y}, {b.x, b.y}};
        seg.brush = {{p.x, p.y}};
        seg.brushWidthPx = 5;
        d.background.motion.segments.push_back(seg);
    }
    d.background.motion.integration = Integration::Streamline;
    Image spin = renderDoc(d, photo);
    d.background.motion.integration = Integration::Straight;
    Image straight = renderDoc(d, photo);
    ASSERT_FALSE(spin.empty() || straight.empty());
    {
        Image e = spin.clone();
        encodeInPlace(e.view(), ColorSpace::srgb());
        (void)writeImage(std::string(TL_BINARY_DIR) + "/motionblur_spin.png", convert(e.view(), PixelType::U8));
    }
    double ringsSpin = channelPsnr(spin, photo, 0, c, 45, 75), ringsStraight = channelPsnr(straight, photo, 0, c, 45, 75);
    double spokesBefore = channelVariance(photo, 1, c, 45, 75), spokesAfter = channelVariance(spin, 1, c, 45, 75);
    std::printf("spin: rings kept %.2f dB (straight walk %.2f dB); spoke variance %.4f -> %.4f\n", ringsSpin,
                ringsStraight, spokesBefore, spokesAfter);
    EXPECT_GT(ringsSpin, 25.0);
    EXPECT_GT(ringsSpin, ringsStraight + 3.0);
    EXPECT_LT(spokesAfter, 0.3 * spokesBefore);
}

}  // namespace tl::motionblur

namespace tl::motionblur {

TEST(MotionField, StreamlinesFollowTheDiffusedDirectionInsideTheirRegion) {
    // One segment pointing right and down at 45°: every streamline runs that way (the field is
    // constant), seeded every 24 px inside the region only.
    FieldAnnotation a;
    a.from = {100, 100};
    a.to = {130, 130};
    auto lines = fieldStreamlines(320, 240, std::vector<FieldAnnotation>{a}, PixelRect{0, 0, 160, 120});
    ASSERT_TRUE(lines.ok());
    ASSERT_EQ(lines->size(), 5u * 7u);  // 160 / 24 by 120 / 24 seeds, rounded up
    for (const Polyline& l : *lines) {
        ASSERT_GE(l.size(), 3u);
        const glm::vec2 d = l.back() - l.front();
        EXPECT_NEAR(std::atan2(d.y, d.x), std::numbers::pi / 4, 0.05);
        EXPECT_LT(l[l.size() / 2].x, 160.0f + 12.0f);
    }
    EXPECT_TRUE(fieldStreamlines(320, 240, {}).value().empty()) << "no annotation, no field";
}

}  // namespace tl::motionblur
