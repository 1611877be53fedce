#include "core/image/weighted_sum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "core/parallel.h"
#include "support/test_support.h"

namespace tl {
namespace {

// Frame `frame`: a deterministic pseudo-random pattern in [-1, 2), so the sums exercise sign and rounding.
Image makeFrame(int frame, int w, int h, int channels, PixelType type) {
    return test::noiseImage(frame, w, h, channels, type, -1.0f, 2.0f);
}

std::vector<ConstImageView> viewsOf(const std::vector<Image>& images) {
    std::vector<ConstImageView> v;
    for (const Image& i : images) v.push_back(i.view());
    return v;
}

// The reference: per sample, in float, k = 0…K−1, mul then add (acc starts at w_0 · x_0).
Image referenceSum(const std::vector<Image>& in, const std::vector<float>& w) {
    Image out(in[0].width(), in[0].height(), in[0].channels(), PixelType::Float);
    for (int y = 0; y < out.height(); ++y)
        for (int x = 0; x < out.width(); ++x)
            for (int c = 0; c < out.channels(); ++c) {
                float acc = w[0] * sampleAsFloat(in[0], x, y, c);
                for (std::size_t k = 1; k < in.size(); ++k) {
                    float t = w[k] * sampleAsFloat(in[k], x, y, c);
                    acc = acc + t;
                }
                out.at<float>(x, y, c) = acc;
            }
    return out;
}

TEST(WeightedSum, KnownSumsOfConstantFrames) {
    std::vector<Image> in;
    for (float v : {1.0f, 2.0f, 4.0f}) {
        Image f(5, 3, 4, PixelType::Float);
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 5 * 4; ++x) f.row<float>(y)[x] = v;
        in.push_back(std::move(f));
    }
    const std::vector<float> w = {0.5f, 0.25f, 2.0f};  // 0.5 + 0.5 + 8 = 9
    Image out(5, 3, 4, PixelType::Float);
    ASSERT_TRUE(weightedSum(viewsOf(in), w, out));
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5 * 4; ++x) EXPECT_EQ(out.row<float>(y)[x], 9.0f);
}

TEST(WeightedSum, MatchesTheReferenceBitForBitForEveryInputType) {
    for (PixelType type : {PixelType::U8, PixelType::U16, PixelType::Half, PixelType::Float}) {
        for (int channels : {1, 3, 4}) {
            std::vector<Image> in;
            for (int k = 0; k < 5; ++k) in.push_back(makeFrame(k, 97, 61, channels, type));
            const std::vector<float> w = {0.1f, -0.3f, 1.7f, 0.0f, 0.33f};
            Image out(97, 61, channels, PixelType::Float);
            ASSERT_TRUE(weightedSum(viewsOf(in), w, out));
            EXPECT_TRUE(identical(out, referenceSum(in, w)))
                << pixelTypeName(type) << " with " << channels << " channels";
        }
    }
}

TEST(WeightedSum, LongSumsOverWideRowsMatchTheReferenceBitForBit) {
    // K = 30 takes the inputs in several chunks (partial sums wait in the row buffer), and rows
    // of 601 × 4 samples span more than one segment.
    for (PixelType type : {PixelType::Half, PixelType::U8}) {
        std::vector<Image> in;
        std::vector<float> w;
        for (int k = 0; k < 30; ++k) {
            in.push_back(makeFrame(k, 601, 3, 4, type));
            w.push_back(0.05f * float(k % 7) - 0.1f);
        }
        for (PixelType outType : {PixelType::Float, PixelType::Half}) {
            Image out(601, 3, 4, outType);
            ASSERT_TRUE(weightedSum(viewsOf(in), w, out));
            Image ref = referenceSum(in, w);
            EXPECT_TRUE(identical(out, outType == PixelType::Float ? std::move(ref) : convert(ref, PixelType::Half)))
                << pixelTypeName(type) << " → " << pixelTypeName(outType);
        }
    }
}

TEST(WeightedSum, LargeOutputsWrittenPastTheCacheMatchTheReference) {
    // 4 MiB and more of output goes out with streaming stores.
    std::vector<Image> in;
    for (int k = 0; k < 2; ++k) in.push_back(makeFrame(k, 1024, 512, 4, PixelType::Half));
    const std::vector<float> w = {0.75f, -0.5f};
    Image ref = referenceSum(in, w);
    Image outFloat(1024, 512, 4, PixelType::Float), outHalf(1024, 512, 4, PixelType::Half);
    ASSERT_TRUE(weightedSum(viewsOf(in), w, outFloat));
    ASSERT_TRUE(weightedSum(viewsOf(in), w, outHalf));
    EXPECT_TRUE(identical(outFloat, ref));
    EXPECT_TRUE(identical(outHalf, convert(ref, PixelType::Half)));
}

TEST(WeightedSum, HalfOutputIsTheFloatSumRoundedToHalf) {
    std::vector<Image> in;
    for (int k = 0; k < 3; ++k) in.push_back(makeFrame(k, 97, 61, 4, PixelType::Half));
    const std::vector<float> w = {0.25f, 0.5f, 0.125f};
    Image outHalf(97, 61, 4, PixelType::Half), outFloat(97, 61, 4, PixelType::Float);
    ASSERT_TRUE(weightedSum(viewsOf(in), w, outHalf));
    ASSERT_TRUE(weightedSum(viewsOf(in), w, outFloat));
    EXPECT_TRUE(identical(outHalf, convert(outFloat, PixelType::Half)));
}

TEST(WeightedSum, ZeroWeightsGiveZeroAndSkipNothingElse) {
    std::vector<Image> in;
    for (int k = 0; k < 3; ++k) in.push_back(makeFrame(k, 33, 7, 4, PixelType::Half));
    Image out(33, 7, 4, PixelType::Float);
    ASSERT_TRUE(weightedSum(viewsOf(in), std::vector<float>{0.0f, 0.0f, 0.0f}, out));
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 33 * 4; ++x) EXPECT_EQ(std::fabs(out.row<float>(y)[x]), 0.0f);

    // A zero weight drops its frame: the sum of frames 0 and 2 alone.
    ASSERT_TRUE(weightedSum(viewsOf(in), std::vector<float>{1.0f, 0.0f, 1.0f}, out));
    std::vector<Image> two;
    two.push_back(in[0].clone());
    two.push_back(in[2].clone());
    EXPECT_IMAGES_NEAR(out, referenceSum(two, {1.0f, 1.0f}), 0.0f);
}

TEST(WeightedSum, NegativeWeightsSubtract) {
    std::vector<Image> in;
    in.push_back(makeFrame(0, 17, 5, 3, PixelType::Float));
    in.push_back(in[0].clone());
    Image out(17, 5, 3, PixelType::Float);
    ASSERT_TRUE(weightedSum(viewsOf(in), std::vector<float>{1.0f, -1.0f}, out));
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 17 * 3; ++x) EXPECT_EQ(out.row<float>(y)[x], 0.0f);
    ASSERT_TRUE(weightedSum(viewsOf(in), std::vector<float>{-2.0f, 0.5f}, out));
    EXPECT_FLOAT_EQ(out.at<float>(3, 2, 1), -1.5f * in[0].at<float>(3, 2, 1));
}

TEST(WeightedSum, U8InputIsNormalizedToOne) {
    Image a(4, 2, 1, PixelType::U8), b(4, 2, 1, PixelType::U8);
    a.at<std::uint8_t>(0, 0) = 255;
    a.at<std::uint8_t>(1, 0) = 51;
    b.at<std::uint8_t>(0, 0) = 255;
    b.at<std::uint8_t>(2, 1) = 255;
    std::vector<ConstImageView> in = {a.view(), b.view()};
    Image out(4, 2, 1, PixelType::Float);
    ASSERT_TRUE(weightedSum(in, std::vector<float>{0.5f, 0.5f}, out));
    EXPECT_FLOAT_EQ(out.at<float>(0, 0), 1.0f);
    EXPECT_FLOAT_EQ(out.at<float>(1, 0), 0.1f);
    EXPECT_FLOAT_EQ(out.at<float>(2, 1), 0.5f);
    EXPECT_EQ(out.at<float>(3, 1), 0.0f);

    Image c(2, 1, 1, PixelType::U16);
    c.at<std::uint16_t>(0, 0) = 65535;
    std::vector<ConstImageView> in16 = {c.view()};
    Image out16(2, 1, 1, PixelType::Float);
    ASSERT_TRUE(weightedSum(in16, std::vector<float>{2.0f}, out16));
    EXPECT_FLOAT_EQ(out16.at<float>(0, 0), 2.0f);
}

TEST(WeightedSum, NanAndInfInputsPropagate) {
    for (PixelType type : {PixelType::Half, PixelType::Float}) {
        Image f(20, 2, 4, PixelType::Float);
        f.at<float>(3, 1, 2) = std::numeric_limits<float>::quiet_NaN();      // in the SIMD body
        f.at<float>(19, 0, 3) = std::numeric_limits<float>::quiet_NaN();     // in the tail
        f.at<float>(5, 0, 0) = std::numeric_limits<float>::infinity();
        Image g = makeFrame(1, 20, 2, 4, PixelType::Float);
        std::vector<Image> in;
        in.push_back(convert(f, type));
        in.push_back(convert(g, type));
        for (PixelType outType : {PixelType::Half, PixelType::Float}) {
            Image out(20, 2, 4, outType);
            ASSERT_TRUE(weightedSum(viewsOf(in), std::vector<float>{0.5f, 0.5f}, out));
            EXPECT_TRUE(std::isnan(sampleAsFloat(out, 3, 1, 2)));
            EXPECT_TRUE(std::isnan(sampleAsFloat(out, 19, 0, 3)));
            EXPECT_TRUE(std::isinf(sampleAsFloat(out, 5, 0, 0)));
            EXPECT_FALSE(std::isnan(sampleAsFloat(out, 4, 1, 2)));
        }
        // A zero weight on a NaN is still NaN (0 · NaN), as IEEE arithmetic says.
        Image out(20, 2, 4, PixelType::Float);
        ASSERT_TRUE(weightedSum(viewsOf(in), std::vector<float>{0.0f, 1.0f}, out));
        EXPECT_TRUE(std::isnan(out.at<float>(3, 1, 2)));
    }
}

TEST(WeightedSum, IsBitIdenticalForOneAndTwoThreads) {
    const int saved = threadCount();
    for (PixelType type : {PixelType::Half, PixelType::U8, PixelType::Float}) {
        std::vector<Image> in;
        for (int k = 0; k < 9; ++k) in.push_back(makeFrame(k, 481, 129, 4, type));
        std::vector<float> w;
        for (int k = 0; k < 9; ++k) w.push_back(0.37f * float(k) - 1.1f);
        for (PixelType outType : {PixelType::Half, PixelType::Float}) {
            Image one(481, 129, 4, outType), two(481, 129, 4, outType);
            setThreadCount(1);
            ASSERT_TRUE(weightedSum(viewsOf(in), w, one));
            setThreadCount(2);
            ASSERT_TRUE(weightedSum(viewsOf(in), w, two));
            EXPECT_TRUE(identical(one, two)) << pixelTypeName(type) << " → " << pixelTypeName(outType);
        }
    }
    setThreadCount(saved);
}

TEST(WeightedSum, WorksOnCroppedViewsWithForeignStrides) {
    std::vector<Image> big;
    for (int k = 0; k < 3; ++k) big.push_back(makeFrame(k, 50, 40, 4, PixelType::Half));
    std::vector<ConstImageView> crops;
    std::vector<Image> copies;
    for (const Image& b : big) {
        crops.push_back(b.view().crop(3, 5, 41, 17));
        copies.push_back(Image::copyOf(crops.back()));
    }
    const std::vector<float> w = {1.0f, 2.0f, 3.0f};
    Image outCrop(41, 17, 4, PixelType::Float);
    ASSERT_TRUE(weightedSum(crops, w, outCrop));
    EXPECT_TRUE(identical(outCrop, referenceSum(copies, w)));
}

TEST(WeightedSum, ShapeMismatchReturnsFalseAndWritesNothing) {
    std::vector<Image> in;
    for (int k = 0; k < 2; ++k) in.push_back(makeFrame(k, 8, 4, 4, PixelType::Half));
    const std::vector<float> w = {1.0f, 1.0f};

    auto untouched = [](const Image& out) {
        Image sentinel(out.spec());
        std::memset(sentinel.view().data(), 0x5a, sentinel.byteSize());
        return sentinel;
    };
    auto check = [&](std::vector<ConstImageView> views, std::vector<float> weights, ImageSpec outSpec) {
        Image out(outSpec);
        Image sentinel = untouched(out);
        copyPixels(sentinel, out);
        EXPECT_FALSE(weightedSum(views, weights, out));
        EXPECT_TRUE(identical(out, sentinel));
    };
    check(viewsOf(in), w, {7, 4, 4, PixelType::Float});              // width
    check(viewsOf(in), w, {8, 3, 4, PixelType::Float});              // height
    check(viewsOf(in), w, {8, 4, 3, PixelType::Float});              // channels
    check(viewsOf(in), w, {8, 4, 4, PixelType::U8});                 // output type
    check(viewsOf(in), {1.0f}, {8, 4, 4, PixelType::Float});         // weight count
    check({}, {}, {8, 4, 4, PixelType::Float});                      // no inputs
    Image other = makeFrame(2, 8, 4, 4, PixelType::Float);           // input types differ
    check({in[0].view(), other.view()}, w, {8, 4, 4, PixelType::Float});
    Image narrow = makeFrame(2, 8, 3, 4, PixelType::Half);           // input sizes differ
    check({in[0].view(), narrow.view()}, w, {8, 4, 4, PixelType::Float});
}

}  // namespace
}  // namespace tl
