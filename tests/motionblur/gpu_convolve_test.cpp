#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "gpu/gpu_fixture.h"
#include "motionblur/composite.h"
#include "motionblur/gpu_convolve.h"
#include "motionblur/kernels.h"
#include "support/test_support.h"

namespace tl::motionblur {

using gpu::test::GpuFixture;

TEST_F(GpuFixture, PsfBlurMatchesCpu) {
    // Same taps in the same order without fused multiply-adds: the CPU loop and the shader
    // agree to float rounding of the order-independent parts (the texture path is exact float).
    Image src = test::noiseImage(11, 97, 61, 4, PixelType::Float, -0.5f, 1.5f);
    auto pass = ConvolvePass::create();
    ASSERT_TRUE(pass.ok()) << pass.error().message;
    for (float th : {0.0f, 30.0f, 45.0f, 117.0f}) {
        float t = th * std::numbers::pi_v<float> / 180.0f;
        glm::vec2 v = 21.0f * glm::vec2(std::cos(t), -std::sin(t));
        Kernel k = psfFromSegment(glm::vec2(0.0f), v);
        Image cpu(97, 61, 4, PixelType::Float), gpu(97, 61, 4, PixelType::Float);
        convolve(src.view(), k, cpu.view());
        ASSERT_TRUE(pass->run(src.view(), k, gpu.view()).ok());
        EXPECT_IMAGES_NEAR(cpu.view(), gpu.view(), 1e-6f);
    }
    glm::vec2 path[] = {{0, 0}, {9, 4}, {2, 13}};
    Kernel k = psfFromPath(path);
    Image cpu(97, 61, 4, PixelType::Float), gpu(97, 61, 4, PixelType::Float);
    convolve(src.view(), k, cpu.view());
    ASSERT_TRUE(convolveGpu(context(), src.view(), k, gpu.view()).ok());
    EXPECT_IMAGES_NEAR(cpu.view(), gpu.view(), 1e-6f);
}

}  // namespace tl::motionblur

namespace tl::motionblur {

TEST_F(GpuFixture, CompositeOnTheGpuMatchesTheCpu) {
    // Two objects over a moving background through the compositor, kernel blurs on the GPU.
    const int W = 120, H = 80;
    Image photo = test::noiseImage(12, W, H, 3, PixelType::Float, 0.0f, 1.0f);
    std::vector<std::uint16_t> depth(W * H, 0);
    for (int y = 20; y < 50; ++y)
        for (int x = 30; x < 70; ++x) depth[y * W + x] = 1;
    for (int y = 35; y < 60; ++y)
        for (int x = 60; x < 90; ++x) depth[y * W + x] = 2;
    CompositeInput ci;
    ci.photo = photo.view();
    ci.depth = &depth;
    ci.objects.resize(3);
    glm::vec2 a[] = {{0, 0}, {-8, 3}}, b[] = {{0, 0}, {14, 0}}, c[] = {{0, 0}, {0, 10}};
    Kernel k0 = psfFromPath(anchorTrajectory(a, Anchor::Middle)), k1 = psfFromPath(anchorTrajectory(b, Anchor::Middle)),
           k2 = psfFromPath(anchorTrajectory(c, Anchor::Start));
    ci.objects[0].kernels = {k0, k0, k0};
    ci.objects[0].direction = glm::normalize(glm::vec2(-8, 3));
    ci.objects[1].kernels = {k1, k1, k1};
    ci.objects[1].direction = {1, 0};
    ci.objects[2].kernels = {k2, k2, k2};
    ci.objects[2].direction = {0, 1};
    SilentProgress progress;
    auto cpu = compositeLayers(ci, progress);
    ci.gpu = &context();
    auto gpu = compositeLayers(ci, progress);
    ASSERT_TRUE(cpu.ok() && gpu.ok()) << (gpu.ok() ? "" : gpu.error().message);
    EXPECT_IMAGES_NEAR(cpu->view(), gpu->view(), 1e-5f);
}

}  // namespace tl::motionblur
