// The GLSL twin of the per-pixel temporal sum against the CPU's exact path (OSMesa).
#include <gtest/gtest.h>

#include "gpu/gpu_fixture.h"
#include "support/test_support.h"
#include "temporal/gpu_temporal_sum.h"
#include "temporal/temporal_sum.h"

namespace tl::temporal {
namespace {

class GpuTemporalSumTest : public gpu::test::GpuFixture {};

std::vector<Image> clip(int n, int w, int h) {
    std::vector<Image> f;
    for (int i = 0; i < n; ++i) f.push_back(test::noiseImage(300 + i, w, h, 4, PixelType::Half, 0.f, 1.f));
    return f;
}

CoefficientMap ramp(int w, int h, int n) {
    CoefficientMap c{w, h, n, {}};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            std::vector<float> v(static_cast<std::size_t>(n));
            float s = 0;
            for (int i = 0; i < n; ++i) s += (v[static_cast<std::size_t>(i)] = test::noiseSample(9 + i, x / 4, y / 4, 0, 0.f, 1.f) + (i == 0 && x < w / 4 ? 5.f : 0.f));
            for (auto& e : v) c.values.push_back(e / s);
        }
    return c;
}

TEST_F(GpuTemporalSumTest, MatchesTheCpuWithin1e3) {
    const int w = 61, h = 37;
    auto frames = clip(24, w, h);
    for (int n : {2, 3, 6}) {
        std::vector<ShutterFunction> s = {deltaShutter(0, 16), boxShutter(8, 16), deltaShutter(15, 16), ShutterFunction{{1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0}},
                                          boxShutter(16), ShutterFunction{std::vector<float>(16, 0.f)}};
        s.resize(static_cast<std::size_t>(n));
        ShutterSet set(s);
        CoefficientMap c = ramp(w, h, n);
        auto gpuSum = GpuTemporalSum::create();
        ASSERT_TRUE(gpuSum) << gpuSum.error().message;
        for (int first : {0, 1, 5}) {
            std::vector<ConstImageView> views;
            for (int k = 0; k < 16; ++k) views.push_back(frames[static_cast<std::size_t>(first + k)].view());
            for (auto method : {InterpolationMethod::Exact, InterpolationMethod::Naive}) {
                TemporalSumParams p{method};
                Image cpu(w, h, 4, PixelType::Float), gpu(w, h, 4, PixelType::Float);
                ASSERT_TRUE(temporalSum(set, c, views, cpu, p));
                ASSERT_TRUE(gpuSum->run(set, c, views, first, gpu, p));
                EXPECT_IMAGES_NEAR(gpu.view(), cpu.view(), 1e-3f) << "N " << n << " first " << first;
            }
            if (first == 1) EXPECT_EQ(gpuSum->uploads(), 0);  // the ring kept frames 1…15; 16 went in with the naive run
        }
    }
}

TEST_F(GpuTemporalSumTest, RingUploadsOnlyEnteringFramesAndAggregates) {
    const int w = 30, h = 20;
    auto frames = clip(20, w, h);
    ShutterSet set(std::vector<ShutterFunction>{deltaShutter(0, 8), deltaShutter(7, 8)});
    auto g = GpuTemporalSum::create();
    ASSERT_TRUE(g);
    CoefficientMap half = ramp((w + 1) / 2, (h + 1) / 2, 2);
    for (int first = 0; first < 4; ++first) {
        std::vector<ConstImageView> views;
        for (int k = 0; k < 8; ++k) views.push_back(frames[static_cast<std::size_t>(first + k)].view());
        Image cpu(w, h, 4, PixelType::Float), gpu(w, h, 4, PixelType::Float);
        ASSERT_TRUE(temporalSum(set, half, views, cpu, {InterpolationMethod::Exact}));
        ASSERT_TRUE(g->run(set, half, views, first, gpu, {InterpolationMethod::Exact}));
        EXPECT_EQ(g->uploads(), first == 0 ? 8 : 1);
        EXPECT_IMAGES_NEAR(gpu.view(), cpu.view(), 1e-3f);
    }
}

}  // namespace
}  // namespace tl::temporal
