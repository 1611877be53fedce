#include "gpu/weighted_sum.h"

#include <gtest/gtest.h>

#include <vector>

#include "core/image/weighted_sum.h"
#include "gpu_fixture.h"
#include "support/test_support.h"

namespace tl::gpu {
namespace {

using test::GpuFixture;

// Frame `frame`: a deterministic pseudo-random pattern in [-0.5, 1.5).
Image makeFrame(int frame, int w, int h, int channels, PixelType type) {
    return tl::test::noiseImage(frame + 1, w, h, channels, type, -0.5f, 1.5f);
}

std::vector<float> weightsFor(int k) {
    std::vector<float> w;
    for (int i = 0; i < k; ++i) w.push_back(i % 3 == 2 ? -0.25f : 1.0f / float(k) + 0.01f * float(i));
    return w;
}

Image cpuSum(const std::vector<ConstImageView>& in, const std::vector<float>& w, PixelType outType) {
    Image out(in[0].width(), in[0].height(), in[0].channels(), outType);
    EXPECT_TRUE(tl::weightedSum(in, w, out));
    return out;
}

TEST_F(GpuFixture, WeightedSumMatchesTheCpuTwin) {
    auto pass = WeightedSumPass::create();
    ASSERT_TRUE(pass) << pass.error().message;
    for (PixelType inType : {PixelType::Half, PixelType::Float, PixelType::U8, PixelType::U16}) {
        for (int k : {1, 3, 9}) {
            std::vector<Image> frames;
            std::vector<ConstImageView> views;
            for (int i = 0; i < k; ++i) frames.push_back(makeFrame(i, 97, 61, 4, inType));
            for (const Image& f : frames) views.push_back(f.view());
            const std::vector<float> w = weightsFor(k);
            for (PixelType outType : {PixelType::Float, PixelType::Half}) {
                Image gpu(97, 61, 4, outType);
                ASSERT_TRUE(pass->run(views, w, gpu));
                EXPECT_IMAGES_NEAR(gpu, cpuSum(views, w, outType), 1e-3f)
                    << pixelTypeName(inType) << " K=" << k << " → " << pixelTypeName(outType);
            }
        }
    }
}

TEST_F(GpuFixture, WeightedSumOfFewerChannelsReadsBackThoseChannels) {
    for (int channels : {1, 3}) {
        std::vector<Image> frames;
        std::vector<ConstImageView> views;
        for (int i = 0; i < 3; ++i) frames.push_back(makeFrame(i, 33, 17, channels, PixelType::Half));
        for (const Image& f : frames) views.push_back(f.view());
        const std::vector<float> w = {0.5f, 0.25f, 0.25f};
        Image gpu(33, 17, channels, PixelType::Float);
        Status s = weightedSum(context(), views, w, gpu);  // the context-cached pass
        ASSERT_TRUE(s) << s.error().message;
        EXPECT_IMAGES_NEAR(gpu, cpuSum(views, w, PixelType::Float), 1e-3f) << channels << " channels";
    }
}

TEST_F(GpuFixture, FramesStayResidentAndLayersCanBeNamedInAnyOrder) {
    // A sliding window over a clip: five layers, the sixth frame replaces the oldest.
    auto pass = WeightedSumPass::create();
    ASSERT_TRUE(pass);
    auto stack = FrameStack::create(45, 23, 5, PixelType::Half);
    ASSERT_TRUE(stack) << stack.error().message;
    std::vector<Image> clip;
    for (int i = 0; i < 6; ++i) clip.push_back(makeFrame(i, 45, 23, 4, PixelType::Half));
    for (int i = 0; i < 5; ++i) ASSERT_TRUE(stack->upload(i, clip[i]));
    ASSERT_TRUE(stack->upload(0, clip[5]));  // layer 0 now holds frame 5

    const std::vector<int> layers = {1, 2, 3, 4, 0};  // frames 1…5 in time order
    const std::vector<float> w = {0.1f, 0.2f, 0.4f, 0.2f, 0.1f};
    std::vector<ConstImageView> views;
    for (int i = 1; i <= 5; ++i) views.push_back(clip[i].view());

    Image gpu(45, 23, 4, PixelType::Float);
    ASSERT_TRUE(pass->run(*stack, layers, w, gpu));
    EXPECT_IMAGES_NEAR(gpu, cpuSum(views, w, PixelType::Float), 1e-3f);

    // The result can stay on the GPU as well, and be read later.
    auto out = Texture::create2D(45, 23, TextureFormat::RGBA16F);
    ASSERT_TRUE(out);
    ASSERT_TRUE(pass->run(*stack, layers, w, *out));
    Image later(45, 23, 4, PixelType::Half);
    ASSERT_TRUE(out->download(later));
    EXPECT_IMAGES_NEAR(later, cpuSum(views, w, PixelType::Half), 1e-3f);
}

TEST_F(GpuFixture, WeightedSumRejectsBadArguments) {
    auto pass = WeightedSumPass::create();
    ASSERT_TRUE(pass);
    auto stack = FrameStack::create(8, 8, 2, PixelType::Float);
    ASSERT_TRUE(stack);
    Image out(8, 8, 4, PixelType::Float);
    const std::vector<float> w = {1.0f, 1.0f};
    EXPECT_FALSE(pass->run(*stack, std::vector<int>{0, 2}, w, out));   // no layer 2
    EXPECT_FALSE(pass->run(*stack, std::vector<int>{0}, w, out));      // counts differ
    Image small(7, 8, 4, PixelType::Float);
    EXPECT_FALSE(pass->run(*stack, std::vector<int>{0, 1}, w, small)); // size differs
    Image u8(8, 8, 4, PixelType::U8);
    EXPECT_FALSE(pass->run(*stack, std::vector<int>{0, 1}, w, u8));    // output type
}

TEST_F(GpuFixture, WeightedSumPropagatesNan) {
    Image f = makeFrame(0, 16, 4, 4, PixelType::Float);
    f.at<float>(5, 2, 1) = std::numeric_limits<float>::quiet_NaN();
    std::vector<ConstImageView> views = {f.view()};
    Image gpu(16, 4, 4, PixelType::Float);
    ASSERT_TRUE(weightedSum(context(), views, std::vector<float>{0.5f}, gpu));
    EXPECT_TRUE(std::isnan(gpu.at<float>(5, 2, 1)));
    EXPECT_FALSE(std::isnan(gpu.at<float>(4, 2, 1)));
}

}  // namespace
}  // namespace tl::gpu
