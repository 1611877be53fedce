#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gpu/gpu_fixture.h"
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
