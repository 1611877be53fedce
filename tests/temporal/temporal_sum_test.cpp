// The per-pixel temporal sum and the box running sum.
#include <gtest/gtest.h>

#include "core/image/weighted_sum.h"
#include "temporal/temporal_sum.h"
#include "support/test_support.h"

namespace tl::temporal {
namespace {

std::vector<Image> clip(int n, int w, int h, int channels = 4) {
    std::vector<Image> f;
    for (int i = 0; i < n; ++i) f.push_back(test::noiseImage(100 + i, w, h, channels, PixelType::Half, 0.f, 1.f));
    return f;
}
std::vector<ConstImageView> views(const std::vector<Image>& f, int first, int count) {
    std::vector<ConstImageView> v;
    for (int i = first; i < first + count; ++i) v.push_back(f[static_cast<std::size_t>(i)].view());
    return v;
}

TEST(ShutterSum, DeltaReproducesAndShifts) {
    auto f = clip(32, 37, 21);
    Image out(37, 21, 4, PixelType::Half);
    ASSERT_TRUE(shutterSum(deltaShutter(0, 16), views(f, 3, 16), out, true));
    EXPECT_TRUE(identical(out.view(), f[3].view()));
    ASSERT_TRUE(shutterSum(deltaShutter(15, 16), views(f, 3, 16), out, true));
    EXPECT_TRUE(identical(out.view(), f[18].view()));
    EXPECT_FALSE(shutterSum(deltaShutter(0, 16), views(f, 3, 15), out, true).ok());
}

TEST(ShutterSum, BoxIsTheMean) {
    auto f = clip(8, 33, 17, 3);
    Image out(33, 17, 3, PixelType::Float);
    ASSERT_TRUE(shutterSum(boxShutter(5, 8), views(f, 0, 8), out, true));
    double worst = 0;
    for (int y = 0; y < 17; ++y)
        for (int x = 0; x < 33; ++x)
            for (int c = 0; c < 3; ++c) {
                double m = 0;
                for (int k = 0; k < 5; ++k) m += float(f[k].at<half>(x, y, c));
                worst = std::max(worst, std::abs(m / 5 - out.at<float>(x, y, c)));
            }
    EXPECT_LT(worst, 1e-6);
}

TEST(TemporalSum, UniformCoefficientsEqualTheShutterSum) {
    auto f = clip(16, 70, 9);
    std::vector<ShutterFunction> s = {deltaShutter(0, 16), boxShutter(8, 16)};
    ShutterSet set(s);
    for (auto method : {InterpolationMethod::Lut, InterpolationMethod::Exact, InterpolationMethod::Naive}) {
        for (int which = 0; which < 2; ++which) {
            Image a(70, 9, 4, PixelType::Float), b(70, 9, 4, PixelType::Float);
            ASSERT_TRUE(temporalSum(set, CoefficientMap::uniform(70, 9, 2, which), views(f, 0, 16), a, {method}));
            ASSERT_TRUE(shutterSum(s[which], views(f, 0, 16), b, true));
            EXPECT_IMAGES_NEAR(a.view(), b.view(), 1e-6f);
        }
    }
    // The delta reproduces the input exactly, through the LUT too.
    Image h(70, 9, 4, PixelType::Half);
    ASSERT_TRUE(temporalSum(set, CoefficientMap::uniform(70, 9, 2, 0), views(f, 0, 16), h, {}));
    EXPECT_TRUE(identical(h.view(), f[0].view()));
}

TEST(TemporalSum, PerPixelShutterAndAggregation) {
    const int w = 40, h = 6;
    auto f = clip(16, w, h, 2);
    ShutterSet set(std::vector<ShutterFunction>{deltaShutter(0, 16), deltaShutter(15, 16)});
    CoefficientMap c{w, h, 2, {}};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) c.values.insert(c.values.end(), {1.f - x / float(w - 1), x / float(w - 1)});
    Image out(w, h, 2, PixelType::Float);
    ASSERT_TRUE(temporalSum(set, c, views(f, 0, 16), out, {InterpolationMethod::Exact}));
    for (int x : {0, 13, 26, 39}) {
        std::vector<float> q(16);
        set.interpolate(std::span<const float>(c.at(x, 2), 2), q);
        double expect = 0;
        for (int t = 0; t < 16; ++t) expect += q[t] * float(f[t].at<half>(x, 2, 1));
        EXPECT_NEAR(out.at<float>(x, 2, 1), expect, 1e-5) << x;
    }
    // LUT vs exact: within the weight bound times the samples (≤ 1) summed over the window.
    ShutterLut lut(set);
    Image viaLut(w, h, 2, PixelType::Float);
    ASSERT_TRUE(temporalSum(set, c, views(f, 0, 16), viaLut, {}, &lut));
    EXPECT_IMAGES_NEAR(viaLut.view(), out.view(), 4e-3f);
    // 2×2 aggregation: one q per block, from the half-resolution map.
    CoefficientMap halfRes{w / 2, h / 2, 2, {}};
    for (int y = 0; y < h / 2; ++y)
        for (int x = 0; x < w / 2; ++x) halfRes.values.insert(halfRes.values.end(), {c.at(2 * x, 2 * y)[0], c.at(2 * x, 2 * y)[1]});
    Image agg(w, h, 2, PixelType::Float);
    ASSERT_TRUE(temporalSum(set, halfRes, views(f, 0, 16), agg, {InterpolationMethod::Exact}));
    for (int y = 0; y < h; y += 3)
        EXPECT_FLOAT_EQ(agg.at<float>(9, y, 0), [&] {
            std::vector<float> q(16);
            double e = set.interpolate(std::span<const float>(halfRes.at(4, y / 2), 2), q);
            double s = 0;
            for (int t = 0; t < 16; ++t) s += q[t] * float(f[t].at<half>(9, y, 0));
            return float(s / e);
        }());
}

TEST(BoxRunningSum, BitIdenticalToDirectWhateverThePath) {
    auto f = clip(40, 29, 11);
    BoxRunningSum run(12), direct(12);
    ASSERT_TRUE(run.reset(0, views(f, 0, 12)));
    for (int t = 0; t + 12 + 4 <= 40; t += 4) {
        ASSERT_TRUE(run.advance(views(f, t, 4), views(f, t + 12, 4)));
        ASSERT_TRUE(direct.reset(t + 4, views(f, t + 4, 12)));
        Image a(29, 11, 4, PixelType::Float), b(29, 11, 4, PixelType::Float);
        ASSERT_TRUE(run.write(a, 1.0 / 12));
        ASSERT_TRUE(direct.write(b, 1.0 / 12));
        EXPECT_TRUE(identical(a.view(), b.view()));
        EXPECT_EQ(run.start(), t + 4);
        Image ref(29, 11, 4, PixelType::Float);
        ASSERT_TRUE(shutterSum(boxShutter(12), views(f, t + 4, 12), ref, true));
        EXPECT_IMAGES_NEAR(a.view(), ref.view(), 1e-6f);
    }
    int first = -1, len = 0;
    EXPECT_TRUE(isBoxShutter(ShutterFunction{{0, 0.5f, 0.5f, 0}}, &first, &len));
    EXPECT_EQ(first, 1);
    EXPECT_EQ(len, 2);
    EXPECT_FALSE(isBoxShutter(ShutterFunction{{1, 0, 1}}));
    EXPECT_FALSE(isBoxShutter(ShutterFunction{{1, 0.5f}}));
}

}  // namespace
}  // namespace tl::temporal

namespace tl::temporal {
namespace {
TEST(BoxRunningSum, ExactForEveryHalf) {
    // Every finite half value, as a 1 × 1 frame pair: the running sum of (v) − (0) then + (v) gives
    // v exactly (write() scales by 1).
    Image a(1024, 64, 1, PixelType::Half), z(1024, 64, 1, PixelType::Half);
    for (int b = 0; b < 65536; ++b) {
        half h;
        h.setBits(static_cast<unsigned short>(b));
        a.at<half>(b % 1024, b / 1024) = std::isfinite(float(h)) ? h : half(0.f);
    }
    BoxRunningSum s(1);
    ConstImageView av = a.view(), zv = z.view();
    ASSERT_TRUE(s.reset(0, std::span(&zv, 1)));
    ASSERT_TRUE(s.advance(std::span(&zv, 1), std::span(&av, 1)));
    Image out(1024, 64, 1, PixelType::Float);
    ASSERT_TRUE(s.write(out, 1.0));
    for (int b = 0; b < 65536; ++b) ASSERT_EQ(out.at<float>(b % 1024, b / 1024), float(a.at<half>(b % 1024, b / 1024))) << b;
}
}  // namespace
}  // namespace tl::temporal

namespace tl::temporal {
namespace {
TEST(TemporalSum, PrecomputedWeightsGiveTheSameBits) {
    const int w = 150, h = 21;
    std::vector<Image> f;
    for (int i = 0; i < 9; ++i) f.push_back(test::noiseImage(500 + i, w, h, 4, PixelType::Half, 0.f, 1.f));
    std::vector<ConstImageView> v;
    for (auto& i : f) v.push_back(i.view());
    ShutterSet set(std::vector<ShutterFunction>{deltaShutter(0, 9), boxShutter(9), deltaShutter(8, 9)});
    for (bool agg : {false, true}) {
        const int cw = agg ? (w + 1) / 2 : w, ch = agg ? (h + 1) / 2 : h;
        CoefficientMap c{cw, ch, 3, {}};
        for (int y = 0; y < ch; ++y)
            for (int x = 0; x < cw; ++x) {
                float a = x / float(cw), b = y / float(ch);
                c.values.insert(c.values.end(), {(1 - a) * (1 - b), a, (1 - a) * b});
            }
        for (auto m : {InterpolationMethod::Lut, InterpolationMethod::Exact}) {
            ShutterLut lut(set);
            TemporalSumParams p{m};
            auto pw = precomputeWeights(set, c, w, h, p, &lut);
            ASSERT_TRUE(pw);
            for (PixelType t : {PixelType::Half, PixelType::Float}) {
                Image a(w, h, 4, t), b(w, h, 4, t);
                ASSERT_TRUE(temporalSum(set, c, v, a, p, &lut));
                ASSERT_TRUE(temporalSum(*pw, v, b));
                EXPECT_TRUE(identical(a.view(), b.view())) << agg << " " << int(m);
            }
        }
    }
}
}  // namespace
}  // namespace tl::temporal
