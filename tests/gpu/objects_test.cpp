#include "gpu/objects.h"

#include <gtest/gtest.h>

#include <vector>

#include "gpu/gl.h"
#include "gpu/program.h"
#include "gpu_fixture.h"
#include "support/test_support.h"

namespace tl::gpu {
namespace {

using test::GpuFixture;

TEST_F(GpuFixture, TexturesFreeTheirNames) {
    unsigned name = 0;
    {
        auto t = Texture::create2D(8, 4, TextureFormat::RGBA16F);
        ASSERT_TRUE(t) << t.error().message;
        name = t->name();
        EXPECT_TRUE(glIsTexture(name));
        Texture moved = std::move(*t);
        EXPECT_EQ(t->name(), 0u);
        EXPECT_EQ(moved.name(), name);
        EXPECT_TRUE(glIsTexture(name));
    }
    EXPECT_FALSE(glIsTexture(name));

    auto a = Texture::create2DArray(8, 4, 3, TextureFormat::RGBA8);
    ASSERT_TRUE(a);
    name = a->name();
    *a = Texture();  // assignment frees the old name
    EXPECT_FALSE(glIsTexture(name));
}

TEST_F(GpuFixture, BuffersFreeTheirNames) {
    unsigned name = 0;
    {
        auto b = Buffer::create(256);
        ASSERT_TRUE(b);
        name = b->name();
        EXPECT_TRUE(glIsBuffer(name));
        Buffer other;
        other = std::move(*b);
        EXPECT_EQ(b->name(), 0u);
        EXPECT_TRUE(glIsBuffer(name));
    }
    EXPECT_FALSE(glIsBuffer(name));
}

TEST_F(GpuFixture, ProgramsFreeTheirNames) {
    unsigned name = 0;
    {
        auto p = ComputeProgram::load("core/weighted_sum.comp");
        ASSERT_TRUE(p) << p.error().message;
        name = p->name();
        EXPECT_TRUE(glIsProgram(name));
        EXPECT_EQ(p->localSize()[0] * p->localSize()[1] * p->localSize()[2], 128);
    }
    EXPECT_FALSE(glIsProgram(name));
}

TEST_F(GpuFixture, BufferRoundTripsBytes) {
    std::vector<float> in = {1.0f, -2.5f, 3.25f, 1e-7f};
    auto b = Buffer::create(in.size() * sizeof(float));
    ASSERT_TRUE(b);
    b->upload(std::span<const float>(in));
    std::vector<float> out(in.size());
    b->download(0, std::as_writable_bytes(std::span(out)));
    EXPECT_EQ(in, out);
}

TEST_F(GpuFixture, TextureRoundTripsHalfAndFloatImagesOfOddSizeAndStride) {
    for (PixelType type : {PixelType::Half, PixelType::Float}) {
        for (int channels : {1, 3, 4}) {
            Image img(37, 11, channels, type);
            for (int y = 0; y < 11; ++y)
                for (int x = 0; x < 37; ++x)
                    for (int c = 0; c < channels; ++c) {
                        const float v = 0.25f * float(x) - 0.5f * float(y) + float(c);
                        if (type == PixelType::Half) img.at<half>(x, y, c) = half(v);
                        else img.at<float>(x, y, c) = v;
                    }
            auto t = Texture::create2D(37, 11, textureFormatFor(type));
            ASSERT_TRUE(t);
            ASSERT_TRUE(t->upload(img));
            Image back(img.spec());
            ASSERT_TRUE(t->download(back));
            EXPECT_TRUE(identical(img, back)) << pixelTypeName(type) << " " << channels << " channels";
        }
    }
}

TEST_F(GpuFixture, TextureUploadRejectsAMismatchedImage) {
    auto t = Texture::create2D(8, 8, TextureFormat::RGBA32F);
    ASSERT_TRUE(t);
    Image wrong(9, 8, 4, PixelType::Float);
    Status s = t->upload(wrong);
    EXPECT_FALSE(s);
}

}  // namespace
}  // namespace tl::gpu
