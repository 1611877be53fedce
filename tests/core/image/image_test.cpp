#include "core/image/image.h"

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace tl {

TEST(Image, RowsAre64ByteAlignedAndZeroed) {
    Image img(33, 7, 3, PixelType::Half);
    EXPECT_EQ(img.stride() % 64, 0u);
    EXPECT_GE(img.stride(), 33u * 3 * 2);
    for (int y = 0; y < 7; ++y) EXPECT_EQ(reinterpret_cast<std::uintptr_t>(img.row<half>(y)) % 64, 0u);
    EXPECT_EQ(float(img.at<half>(32, 6, 2)), 0.f);
}

TEST(Image, MatInteropSharesMemory) {
    Image img(16, 8, 4, PixelType::Float);
    cv::Mat m = toMat(img.view());
    EXPECT_EQ(m.type(), CV_32FC4);
    m.at<cv::Vec4f>(3, 5)[2] = 0.75f;  // row 3, column 5
    EXPECT_EQ(img.at<float>(5, 3, 2), 0.75f);
    ImageView back = viewOf(m);
    EXPECT_EQ(back.data(), img.view().data());
    EXPECT_EQ(back.spec(), img.spec());
}

TEST(Image, HalfMatIsCv16F) {
    Image img(4, 4, 2, PixelType::Half);
    EXPECT_EQ(toMat(img.view()).type(), CV_MAKETYPE(CV_16F, 2));
}

TEST(Image, ViewOfRefusesUnsupportedDepths) {
    cv::Mat m(4, 4, CV_64FC1);
    EXPECT_TRUE(viewOf(m).empty());
    cv::Mat five(4, 4, CV_8UC(5));
    EXPECT_TRUE(viewOf(five).empty());
}

TEST(Image, ConvertU8ToFloatNormalizesAndBack) {
    Image img(3, 1, 1, PixelType::U8);
    img.at<std::uint8_t>(0, 0) = 0;
    img.at<std::uint8_t>(1, 0) = 128;
    img.at<std::uint8_t>(2, 0) = 255;
    Image f = convert(img.view(), PixelType::Float);
    EXPECT_FLOAT_EQ(f.at<float>(1, 0), 128.f / 255.f);
    EXPECT_FLOAT_EQ(f.at<float>(2, 0), 1.f);
    Image back = convert(f.view(), PixelType::U8);
    EXPECT_TRUE(identical(back.view(), img.view()));
}

TEST(Image, CropViewsTheSameMemory) {
    Image img(10, 10, 1, PixelType::U16);
    img.at<std::uint16_t>(6, 7) = 4242;
    ConstImageView c = img.view().crop(5, 5, 3, 3);
    EXPECT_EQ(c.at<std::uint16_t>(1, 2), 4242);
}

TEST(Image, IdenticalComparesValuesNotPadding) {
    Image a(5, 3, 3, PixelType::U8), b(5, 3, 3, PixelType::U8);
    EXPECT_TRUE(identical(a.view(), b.view()));
    b.at<std::uint8_t>(4, 2, 2) = 1;
    EXPECT_FALSE(identical(a.view(), b.view()));
}

}  // namespace tl

namespace tl {

TEST(Image, UninitializedHasTheSpecAndAlignedRows) {
    Image img = Image::uninitialized(ImageSpec{33, 7, 4, PixelType::Float});
    EXPECT_EQ(img.spec(), (ImageSpec{33, 7, 4, PixelType::Float}));
    EXPECT_EQ(img.stride() % 64, 0u);
    img.at<float>(32, 6, 3) = 1.5f;
    EXPECT_EQ(img.at<float>(32, 6, 3), 1.5f);
    EXPECT_TRUE(Image::uninitialized(ImageSpec{0, 5, 1, PixelType::U8}).empty());
}

}  // namespace tl

namespace tl {

TEST(ImageBlocks, AFreedLargeBlockIsReusedForTheNextImageOfItsSizeAndStillZeroed) {
    // A large pixel block goes back to a small pool when its image goes, so the next image of
    // that size does not fault its pages in again; a zero-filled image is zero all the same.
    const std::byte* first = nullptr;
    {
        Image a(1024, 512, 4, PixelType::Float);
        first = a.view().data();
        for (int y = 0; y < a.height(); ++y)
            for (int x = 0; x < a.width(); ++x) a.at<float>(x, y, 2) = 7.0f;
    }
    Image b(1024, 512, 4, PixelType::Float);
    EXPECT_EQ(b.view().data(), first) << "the same block";
    double sum = 0;
    for (int y = 0; y < b.height(); ++y)
        for (int x = 0; x < b.width(); ++x) sum += b.at<float>(x, y, 2);
    EXPECT_EQ(sum, 0.0);
    // Another size does not take it; a small image never goes through the pool.
    Image c(1000, 512, 4, PixelType::Float);
    EXPECT_NE(c.view().data(), first);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(Image(3, 3, 1, PixelType::U8).view().data()) % 64, 0u) << "still 64-byte aligned";
}

TEST(ImageBlocks, ThePoolKeepsABoundedAmount) {
    // 40 freed blocks of 16 MiB are far more than the pool keeps (256 MiB): the oldest went, so
    // the first block is not handed out again while the most recent one is.
    std::vector<const std::byte*> blocks;
    {
        std::vector<Image> images;
        for (int i = 0; i < 40; ++i) {
            images.emplace_back(2048, 2048, 1, PixelType::Float);
            blocks.push_back(images.back().view().data());
        }
    }
    Image again(2048, 2048, 1, PixelType::Float);
    EXPECT_NE(again.view().data(), blocks.front());
    EXPECT_EQ(again.view().data(), blocks.back()) << "the most recent block first";
}

}  // namespace tl
