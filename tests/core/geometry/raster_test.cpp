#include "core/geometry/raster.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <glm/geometric.hpp>

#include "core/geometry/polyline.h"
#include "core/geometry/spline.h"

namespace tl {
namespace {

constexpr double kPi = std::numbers::pi;

double maskSum(const Image& m) {
    double s = 0.0;
    for (int y = 0; y < m.height(); ++y)
        for (int x = 0; x < m.width(); ++x) s += sampleAsFloat(m.view(), x, y, 0);
    return s;
}

float maxValue(const Image& m) {
    float v = 0.0f;
    for (int y = 0; y < m.height(); ++y)
        for (int x = 0; x < m.width(); ++x) v = std::max(v, sampleAsFloat(m.view(), x, y, 0));
    return v;
}

Polyline circle(glm::vec2 c, float r, int n = 720) {
    Polyline p;
    for (int i = 0; i < n; ++i) {
        double a = 2.0 * kPi * i / n;
        p.push_back(c + r * glm::vec2(std::cos(a), std::sin(a)));
    }
    return p;
}

Polyline rect(float x0, float y0, float x1, float y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

TEST(FillLasso, SquareAreaMatches) {
    Image m = lassoMask(100, 100, rect(10.3f, 20.7f, 60.8f, 71.1f));
    double area = 50.5 * 50.4;
    EXPECT_NEAR(maskSum(m), area, area * 0.005);
    EXPECT_LE(maxValue(m), 1.0f);
}

TEST(FillLasso, VerticalEdgePixelsCarryTheirExactFraction) {
    Image m = lassoMask(100, 100, rect(10.3f, 20.7f, 60.8f, 71.1f));
    EXPECT_NEAR(m.at<float>(10, 40), 0.7f, 1e-5f);
    EXPECT_NEAR(m.at<float>(60, 40), 0.8f, 1e-5f);
    EXPECT_FLOAT_EQ(m.at<float>(30, 40), 1.0f);
    EXPECT_FLOAT_EQ(m.at<float>(9, 40), 0.0f);
    // Horizontal edge at y = 20.7: within the 1/16 vertical sampling of the exact 0.3.
    EXPECT_NEAR(m.at<float>(30, 20), 0.3f, 1.0f / 16);
    EXPECT_GT(m.at<float>(30, 20), 0.0f);
    EXPECT_LT(m.at<float>(30, 20), 1.0f);
}

TEST(FillLasso, CircleAreaMatchesPiRSquared) {
    for (float r : {5.0f, 20.0f, 37.3f}) {
        Image m = lassoMask(120, 100, circle({60.2f, 50.6f}, r));
        double area = kPi * r * r;
        EXPECT_NEAR(maskSum(m), area, area * 0.005) << "r = " << r;
    }
}

TEST(FillLasso, RotatedSquareAreaMatchesAndEdgesAreFractional) {
    float h = 30.0f;  // half diagonal
    Polyline diamond{{50, 50 - h}, {50 + h, 50}, {50, 50 + h}, {50 - h, 50}};
    Image m = lassoMask(100, 100, diamond);
    double area = 2.0 * h * h;
    EXPECT_NEAR(maskSum(m), area, area * 0.005);
    int fractional = 0;
    for (int x = 0; x < 100; ++x) {
        float v = m.at<float>(x, 40);
        if (v > 0.05f && v < 0.95f) ++fractional;
    }
    EXPECT_GE(fractional, 2);
}

TEST(FillLasso, OrientationDoesNotMatter) {
    Polyline c = circle({40, 40}, 25);
    Polyline reversed(c.rbegin(), c.rend());
    EXPECT_NEAR(maskSum(lassoMask(80, 80, c)), maskSum(lassoMask(80, 80, reversed)), 1e-3);
}

TEST(FillLasso, EvenOddLeavesThePentagramCentreEmptyNonzeroFillsIt) {
    Polyline star;
    for (int i = 0; i < 5; ++i) {
        double a = -kPi / 2 + i * 4.0 * kPi / 5;  // every second vertex of a pentagon
        star.push_back(glm::vec2(50, 50) + 40.0f * glm::vec2(std::cos(a), std::sin(a)));
    }
    Image nz = lassoMask(100, 100, star, FillRule::NonZero);
    Image eo = lassoMask(100, 100, star, FillRule::EvenOdd);
    EXPECT_FLOAT_EQ(nz.at<float>(50, 50), 1.0f);
    EXPECT_FLOAT_EQ(eo.at<float>(50, 50), 0.0f);
    // A point in a tip is inside under both rules.
    EXPECT_FLOAT_EQ(nz.at<float>(50, 15), 1.0f);
    EXPECT_FLOAT_EQ(eo.at<float>(50, 15), 1.0f);
    EXPECT_GT(maskSum(nz), maskSum(eo));
}

TEST(FillLasso, ShapePartlyOutsideIsClipped) {
    // A circle centred left of the image: what is inside is the circular segment x >= 0.
    float r = 40.0f, d = 10.0f;
    Image m = lassoMask(100, 100, circle({-d, 50.0f}, r, 2000));
    double segment = r * r * std::acos(d / r) - d * std::sqrt(r * r - d * d);
    EXPECT_NEAR(maskSum(m), segment, segment * 0.005);
    // Clipped on every side.
    Image all = lassoMask(50, 40, rect(-100, -100, 200, 200));
    EXPECT_NEAR(maskSum(all), 50.0 * 40.0, 1e-3);
    EXPECT_EQ(maskSum(lassoMask(50, 40, rect(60, 10, 90, 30))), 0.0);
    EXPECT_EQ(maskSum(lassoMask(50, 40, rect(-1e30f, -1e30f, -1e29f, 1e30f))), 0.0);
    EXPECT_NEAR(maskSum(lassoMask(50, 40, rect(-1e30f, -1e30f, 1e30f, 1e30f))), 2000.0, 1e-3);
}

TEST(FillLasso, DegenerateInputsGiveEmptyMasks) {
    EXPECT_EQ(maskSum(lassoMask(20, 20, Polyline{})), 0.0);
    EXPECT_EQ(maskSum(lassoMask(20, 20, Polyline{{5, 5}})), 0.0);
    EXPECT_EQ(maskSum(lassoMask(20, 20, Polyline{{5, 5}, {10, 10}})), 0.0);
    EXPECT_EQ(maskSum(lassoMask(20, 20, Polyline{{1, 1}, {10, 10}, {19, 19}})), 0.0);  // collinear
    EXPECT_EQ(maskSum(lassoMask(20, 20, Polyline{{1, 1}, {NAN, 10}, {19, 1}})), 0.0);
    EXPECT_TRUE(lassoBounds(Polyline{{1, 1}, {5, 5}}, 20, 20).empty());
}

TEST(FillLasso, U8MaskMatchesFloatMask) {
    Polyline c = circle({30.5f, 30.5f}, 17.0f);
    Image f = lassoMask(64, 64, c, FillRule::NonZero, PixelType::Float);
    Image u = lassoMask(64, 64, c, FillRule::NonZero, PixelType::U8);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            ASSERT_NEAR(sampleAsFloat(u.view(), x, y, 0), f.at<float>(x, y), 0.5f / 255 + 1e-6f) << x << "," << y;
}

TEST(FillLasso, SplineLassoThroughClickedPoints) {
    // A lasso drawn as a closed Catmull-Rom through four clicks: a smooth blob containing them.
    Polyline clicks{{20, 20}, {80, 25}, {75, 80}, {25, 75}};
    Polyline outline = sampleCatmullRom(clicks, {.maxDeviationPx = 0.1f, .closed = true});
    Image m = lassoMask(100, 100, outline);
    EXPECT_NEAR(maskSum(m), polygonArea(outline), polygonArea(outline) * 0.005);
    EXPECT_GT(polygonArea(outline), polygonArea(clicks));
}

TEST(DrawStroke, HorizontalLineSumsToWidthTimesLengthPlusCaps) {
    float w = 6.0f, len = 100.0f;
    Image m = strokeMask(160, 100, Polyline{{20, 50.3f}, {20 + len, 50.3f}}, w);
    double r = w / 2.0;
    double expected = w * len + kPi * r * r + kPi / 12.0;
    EXPECT_NEAR(maskSum(m), expected, expected * 0.005);
    // Across the middle: 5 full rows and two fractional ones (0.7 and 0.3) summing to the width.
    double column = 0.0;
    for (int y = 0; y < 100; ++y) column += m.at<float>(70, y);
    EXPECT_NEAR(column, w, 1e-4);
    EXPECT_NEAR(m.at<float>(70, 47), 0.7f, 1e-4f);
    EXPECT_NEAR(m.at<float>(70, 53), 0.3f, 1e-4f);
    EXPECT_FLOAT_EQ(m.at<float>(70, 50), 1.0f);
    EXPECT_EQ(m.at<float>(70, 46), 0.0f);
}

TEST(DrawStroke, DiagonalLineSumsToWidthTimesLengthPlusCaps) {
    float w = 4.0f;
    glm::vec2 a(20.2f, 20.7f), b(120.9f, 90.1f);
    Image m = strokeMask(160, 120, Polyline{a, b}, w);
    double r = w / 2.0;
    double expected = w * glm::distance(a, b) + kPi * r * r + kPi / 12.0;
    EXPECT_NEAR(maskSum(m), expected, expected * 0.005);
    EXPECT_LE(maxValue(m), 1.0f);
}

TEST(DrawStroke, ThinLinesKeepTheirWidth) {
    float w = 0.4f;
    Image m = strokeMask(100, 40, Polyline{{10, 20.5f}, {90, 20.5f}}, w);
    EXPECT_NEAR(maskSum(m), w * 80.0, w * 80.0 * 0.02);
    EXPECT_NEAR(maxValue(m), w, 1e-5f);
}

TEST(DrawStroke, RightAngleJoinIsRound) {
    // Union of two capsules meeting at a right angle: w(L1 + L2) + (5/4)πr² − r².
    float w = 8.0f, r = 4.0f;
    Image m = strokeMask(140, 140, Polyline{{20.5f, 20.5f}, {100.5f, 20.5f}, {100.5f, 110.5f}}, w);
    double expected = w * (80.0 + 90.0) + 1.25 * kPi * r * r - r * r;
    EXPECT_NEAR(maskSum(m), expected, expected * 0.005);
    EXPECT_LE(maxValue(m), 1.0f);
    // The outer corner is rounded: the pixel at the square corner's tip is not covered.
    EXPECT_EQ(m.at<float>(104, 16), 0.0f);
    EXPECT_GT(m.at<float>(102, 18), 0.5f);
}

TEST(DrawStroke, DrawingTwiceChangesNothing) {
    Polyline p{{10, 10}, {50, 30}, {20, 60}};
    Image a = strokeMask(80, 80, p, 5.0f);
    Image b = a.clone();
    drawStroke(b.view(), p, 5.0f);
    EXPECT_TRUE(identical(a.view(), b.view()));
}

TEST(DrawStroke, OnlyTheBoundingBoxIsTouched) {
    Polyline p{{30, 30}, {60, 45}};
    PixelRect box = strokeBounds(p, 6.0f, 200, 100);
    EXPECT_FALSE(box.empty());
    Image m = strokeMask(200, 100, p, 6.0f);
    for (int y = 0; y < 100; ++y)
        for (int x = 0; x < 200; ++x)
            if (x < box.x0 || x >= box.x1 || y < box.y0 || y >= box.y1) {
                ASSERT_EQ(m.at<float>(x, y), 0.0f);
            }
}

TEST(DrawStroke, PartlyOutsideIsClipped) {
    Image m = strokeMask(50, 50, Polyline{{-100, 25.5f}, {25, 25.5f}, {25, 1000}}, 4.0f);
    // Inside: the horizontal band x ∈ [0, 25] and the vertical one y ∈ [25.5, 50], both 4 wide,
    // overlapping in a 2 × 2 square, plus the quarter disc (r = 2) of the outer join.
    EXPECT_NEAR(maskSum(m), 4.0 * 25.0 + 4.0 * 24.5 - 2.0 * 2.0 + kPi * 4.0 / 4.0, 0.5);
    EXPECT_EQ(maskSum(strokeMask(50, 50, Polyline{{-100, -100}, {-50, -60}}, 4.0f)), 0.0);
    EXPECT_GT(maskSum(strokeMask(50, 50, Polyline{{-1e30f, 20}, {1e30f, 20}}, 4.0f)), 0.0);
}

TEST(DrawStroke, DegenerateInputsGiveEmptyMasks) {
    EXPECT_EQ(maskSum(strokeMask(20, 20, Polyline{}, 3.0f)), 0.0);
    EXPECT_EQ(maskSum(strokeMask(20, 20, Polyline{{5, 5}}, 3.0f)), 0.0);
    EXPECT_EQ(maskSum(strokeMask(20, 20, Polyline{{5, 5}, {15, 5}}, 0.0f)), 0.0);
    EXPECT_EQ(maskSum(strokeMask(20, 20, Polyline{{5, 5}, {15, 5}}, -2.0f)), 0.0);
    EXPECT_EQ(maskSum(strokeMask(20, 20, Polyline{{5, 5}, {15, 5}}, NAN)), 0.0);
    EXPECT_EQ(maskSum(strokeMask(20, 20, Polyline{{5, 5}, {INFINITY, 5}}, 3.0f)), 0.0);
    // Two points on one spot are a dot: a disc of the stroke's width.
    double dot = maskSum(strokeMask(20, 20, Polyline{{10, 10}, {10, 10}}, 6.0f));
    EXPECT_NEAR(dot, kPi * 9.0 + kPi / 12.0, 0.3);
    // A 3-channel mask is not a mask.
    Image rgb(20, 20, 3, PixelType::Float);
    drawStroke(rgb.view(), Polyline{{5, 5}, {15, 5}}, 3.0f);
    EXPECT_EQ(sampleAsFloat(rgb.view(), 10, 5, 0), 0.0f);
}

TEST(DrawStroke, U8MaskMatchesFloatMask) {
    Polyline p{{5.5f, 7.2f}, {50.1f, 40.7f}};
    Image f = strokeMask(64, 64, p, 3.3f, PixelType::Float);
    Image u = strokeMask(64, 64, p, 3.3f, PixelType::U8);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            ASSERT_NEAR(sampleAsFloat(u.view(), x, y, 0), f.at<float>(x, y), 0.5f / 255 + 1e-6f);
}

TEST(Raster, FourKMasksTouchOnlyTheShape) {
    // Not a benchmark (bench/ holds those): a guard that a 4K mask costs the shape, not a
    // full-image pass per segment.
    Image m(3840, 2160, 1, PixelType::U8);
    Polyline path;
    for (int i = 0; i <= 400; ++i) path.push_back({100.0f + i * 9.0f, 1080.0f + 800.0f * std::sin(i * 0.05f)});
    auto t0 = std::chrono::steady_clock::now();
    drawStroke(m.view(), path, 24.0f);
    fillLasso(m.view(), circle({1920, 1080}, 1000, 4000));
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(ms, 2000.0);
    EXPECT_EQ(m.at<std::uint8_t>(1920, 1080), 255);
    RecordProperty("milliseconds", std::to_string(ms));
    std::printf("4K stroke (400 segments, 24 px) + lasso (r = 1000): %.1f ms\n", ms);
}

}  // namespace
}  // namespace tl
