#include "solvers/gpu/diffusion.h"

#include <gtest/gtest.h>

#include "gpu/gpu_fixture.h"
#include "solvers/diffusion.h"
#include "solvers/reference.h"
#include "support/test_support.h"

namespace tl::solvers::gpu {
namespace {

using tl::gpu::test::GpuFixture;

// The GPU runs the CPU's steps in the same order; GLSL's division (2.5 ulp, the influence
// weights' 1 / (wa + wb)) is the only inexact step, hence 1e-5 on values in [0, 1] rather than 0.
constexpr float kTolerance = 1e-5f;

Image cpu(const Image& mask, const Image& values, const DiffusionParams& p = {}) {
    SilentProgress progress;
    auto r = tl::solvers::diffuse(mask, values, p, progress);
    EXPECT_TRUE(r.ok());
    return r.ok() ? std::move(r).value() : Image();
}

TEST_F(GpuFixture, DiffusionMatchesTheCpuTwin) {
    SilentProgress progress;
    for (auto [w, h, c] : {std::tuple{240, 135, 4}, {97, 61, 3}, {64, 64, 1}, {33, 2, 2}}) {
        const DiffusionProblem p = paperTestPattern(w, h, c);
        auto g = diffuse(context(), p.mask, p.constraints, {}, progress);
        ASSERT_TRUE(g.ok()) << g.error().message;
        EXPECT_IMAGES_NEAR(cpu(p.mask, p.constraints), *g, kTolerance) << w << "x" << h << "x" << c;
    }
}

TEST_F(GpuFixture, DiffusionOnTinyFieldsMatchesTheCpuTwin) {
    SilentProgress progress;
    for (auto [w, h] : {std::pair{1, 1}, {2, 2}, {2, 1}, {3, 5}}) {
        Image mask(w, h, 1, PixelType::U8), values(w, h, 1, PixelType::Float);
        mask.at<std::uint8_t>(0, 0) = 255;
        values.at<float>(0, 0) = 0.25f;
        auto g = diffuse(context(), mask, values, {}, progress);
        ASSERT_TRUE(g.ok()) << g.error().message;
        EXPECT_IMAGES_NEAR(cpu(mask, values), *g, kTolerance) << w << "x" << h;
    }
}

TEST_F(GpuFixture, DiffusionKeepsConstraintsAndConverges) {
    const DiffusionProblem p = paperTestPattern(160, 90, 4);
    SilentProgress progress;
    DiffusionParams params;
    params.converged = true;
    DiffusionStats stats;
    auto g = diffuse(context(), p.mask, p.constraints, params, progress, &stats);
    ASSERT_TRUE(g.ok()) << g.error().message;
    EXPECT_LT(stats.relativeResidual, 1e-6);
    for (int y = 0; y < 90; ++y)
        for (int x = 0; x < 160; ++x)
            if (p.mask.at<std::uint8_t>(x, y)) {
                for (int c = 0; c < 4; ++c) ASSERT_EQ(g->at<float>(x, y, c), p.constraints.at<float>(x, y, c));
            }
    EXPECT_IMAGES_NEAR(cpu(p.mask, p.constraints, params), *g, 1e-4f);
}

TEST_F(GpuFixture, DiffusionRefusesWhatTheCpuRefuses) {
    SilentProgress progress;
    Image mask(8, 8, 1, PixelType::U8), values(8, 9, 1, PixelType::Float);
    EXPECT_FALSE(diffuse(context(), mask, values, {}, progress).ok());
}

}  // namespace
}  // namespace tl::solvers::gpu
