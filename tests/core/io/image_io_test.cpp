#include "core/io/image_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/io/atomic_file.h"
#include "support/test_support.h"

namespace tl {

namespace {
Image ramp(int w, int h, int ch, PixelType t, float scale = 1.0f) {
    Image f(w, h, ch, PixelType::Float);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < ch; ++c)
                f.at<float>(x, y, c) = scale * float((x * 7 + y * 13 + c * 29) % 97) / 96.0f;
    return convert(f.view(), t);
}
}  // namespace

struct RoundTripCase {
    const char* ext;
    PixelType type;
    int channels;
};

class ImageRoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(ImageRoundTrip, ValuesComeBackExactly) {
    auto [ext, type, channels] = GetParam();
    test::ScratchDir dir;
    Image img = ramp(37, 23, channels, type);
    std::string path = dir.file(std::string("img.") + ext);
    ASSERT_TRUE(writeImage(path, img).ok());
    auto back = readImage(path);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->type(), type);
    EXPECT_EQ(back->channels(), channels);
    EXPECT_TRUE(identical(back->view(), img.view()));
}

INSTANTIATE_TEST_SUITE_P(
    EveryFormatAndDepth, ImageRoundTrip,
    ::testing::Values(RoundTripCase{"png", PixelType::U8, 1}, RoundTripCase{"png", PixelType::U8, 3},
                      RoundTripCase{"png", PixelType::U8, 4}, RoundTripCase{"png", PixelType::U16, 3},
                      RoundTripCase{"png", PixelType::U16, 4}, RoundTripCase{"tif", PixelType::U8, 3},
                      RoundTripCase{"tif", PixelType::U16, 4}, RoundTripCase{"tif", PixelType::Float, 3},
                      RoundTripCase{"exr", PixelType::Half, 3}, RoundTripCase{"exr", PixelType::Half, 4},
                      RoundTripCase{"exr", PixelType::Float, 4}, RoundTripCase{"exr", PixelType::Float, 1}));

TEST(ImageIo, ExrKeepsValuesAboveOneAndNegatives) {
    test::ScratchDir dir;
    Image img(4, 2, 3, PixelType::Float);
    img.at<float>(0, 0, 0) = 37.5f;
    img.at<float>(3, 1, 2) = -0.25f;
    ASSERT_TRUE(writeImage(dir.file("hdr.exr"), img).ok());
    auto back = readImage(dir.file("hdr.exr"));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->at<float>(0, 0, 0), 37.5f);
    EXPECT_EQ(back->at<float>(3, 1, 2), -0.25f);
}

TEST(ImageIo, RadianceHdrKeepsBrightValuesWithinItsPrecision) {
    test::ScratchDir dir;
    Image img(8, 8, 3, PixelType::Float);
    img.at<float>(2, 2, 1) = 12.0f;
    img.at<float>(5, 5, 0) = 0.5f;
    ASSERT_TRUE(writeImage(dir.file("a.hdr"), img).ok());
    auto back = readImage(dir.file("a.hdr"));
    ASSERT_TRUE(back.ok());
    EXPECT_NEAR(back->at<float>(2, 2, 1), 12.0f, 12.0f / 128);  // RGBE keeps 8 mantissa bits
    EXPECT_NEAR(back->at<float>(5, 5, 0), 0.5f, 0.5f / 128);
}

TEST(ImageIo, JpegRoundTripIsClose) {
    test::ScratchDir dir;
    Image img(64, 48, 3, PixelType::U8);  // smooth, as photographs are
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) img.at<std::uint8_t>(x, y, c) = static_cast<std::uint8_t>(x * 2 + y * 2 + c * 10);
    ASSERT_TRUE(writeImage(dir.file("a.jpg"), img).ok());
    auto back = readImage(dir.file("a.jpg"));
    ASSERT_TRUE(back.ok());
    EXPECT_GT(test::psnr(back->view(), img.view()), 30.0);
}

TEST(ImageIo, PremultipliedExrAlphaIsPreservedAndFlagged) {
    test::ScratchDir dir;
    Image img(2, 1, 4, PixelType::Half);
    img.at<half>(0, 0, 0) = half(0.1f);  // premultiplied: colour ≤ alpha
    img.at<half>(0, 0, 3) = half(0.2f);
    img.alphaAssociated = true;
    ASSERT_TRUE(writeImage(dir.file("a.exr"), img).ok());
    auto back = readImage(dir.file("a.exr"));
    ASSERT_TRUE(back.ok());
    EXPECT_TRUE(back->alphaAssociated);
    EXPECT_EQ(float(back->at<half>(0, 0, 0)), float(half(0.1f)));
    EXPECT_EQ(float(back->at<half>(0, 0, 3)), float(half(0.2f)));
}

TEST(ImageIo, StraightPngAlphaIsNotPremultipliedOnRead) {
    test::ScratchDir dir;
    Image img(1, 1, 4, PixelType::U8);
    img.at<std::uint8_t>(0, 0, 0) = 200;
    img.at<std::uint8_t>(0, 0, 3) = 10;
    ASSERT_TRUE(writeImage(dir.file("a.png"), img).ok());
    auto back = readImage(dir.file("a.png"));
    ASSERT_TRUE(back.ok());
    EXPECT_FALSE(back->alphaAssociated);
    EXPECT_EQ(back->at<std::uint8_t>(0, 0, 0), 200);
}

TEST(ImageIo, FloatToPngClampsAndQuantizesTo16Bit) {
    test::ScratchDir dir;
    Image img(3, 1, 1, PixelType::Float);
    img.at<float>(0, 0) = -1.0f;
    img.at<float>(1, 0) = 0.5f;
    img.at<float>(2, 0) = 7.0f;
    ASSERT_TRUE(writeImage(dir.file("a.png"), img).ok());
    auto back = readImage(dir.file("a.png"));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->type(), PixelType::U16);
    EXPECT_EQ(back->at<std::uint16_t>(0, 0), 0);
    EXPECT_EQ(back->at<std::uint16_t>(1, 0), 32768);
    EXPECT_EQ(back->at<std::uint16_t>(2, 0), 65535);
}

TEST(ImageIoBadInput, MissingFileNamesIt) {
    auto r = readImage("/nonexistent/x.png");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("\"/nonexistent/x.png\""), std::string::npos);
    EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
}

TEST(ImageIoBadInput, TruncatedPngIsAClearError) {
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("full.png"), ramp(200, 100, 3, PixelType::U8)).ok());
    std::ifstream in(dir.file("full.png"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir.file("cut.png"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    auto r = readImage(dir.file("cut.png"));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("cut.png"), std::string::npos);
}

TEST(ImageIoBadInput, ATruncatedJpegIsDamagedNotGreyFilled) {
    // libjpeg fills a cut file's missing rows with grey and only warns; the warning is an error here.
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("full.jpg"), ramp(200, 100, 3, PixelType::U8)).ok());
    ASSERT_TRUE(readImage(dir.file("full.jpg")).ok());
    std::ifstream in(dir.file("full.jpg"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir.file("cut.jpg"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    auto r = readImage(dir.file("cut.jpg"));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
    EXPECT_NE(r.error().message.find("cut.jpg\": the image data is damaged or truncated"), std::string::npos)
        << r.error().message;
}

TEST(ImageIoBadInput, TextFileNamedPngIsRefused) {
    test::ScratchDir dir;
    std::ofstream(dir.file("notes.png")) << "this is not an image\n";
    auto r = readImage(dir.file("notes.png"));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("notes.png"), std::string::npos);
}

namespace {
/// CRC-32 as PNG chunks use it (ISO 3309), so a doctored header still passes libpng's checks.
std::uint32_t pngCrc(const std::string& bytes, std::size_t from, std::size_t count) {
    std::uint32_t c = 0xffffffffu;
    for (std::size_t i = from; i < from + count; ++i) {
        c ^= static_cast<unsigned char>(bytes[i]);
        for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xffffffffu;
}
}  // namespace

TEST(ImageIoBadInput, HugeHeaderIsRefusedBeforeAllocating) {
    // A valid 8-bit PNG whose IHDR (with a correct CRC) claims 100000 x 100000 pixels.
    test::ScratchDir dir;
    Image small(1, 1, 1, PixelType::U8);
    ASSERT_TRUE(writeImage(dir.file("small.png"), small).ok());
    std::ifstream in(dir.file("small.png"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    ASSERT_EQ(bytes.substr(12, 4), "IHDR");
    auto put = [&](std::size_t at, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<char>((v >> (24 - 8 * i)) & 0xff);
    };
    put(16, 100000);                      // width
    put(20, 100000);                      // height
    put(29, pngCrc(bytes, 12, 17));       // CRC over "IHDR" + 13 data bytes
    std::ofstream(dir.file("huge.png"), std::ios::binary) << bytes;
    auto r = readImage(dir.file("huge.png"));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().message, "\"" + dir.file("huge.png") +
                                     "\": the header claims 100000x100000 pixels, over the limit of 268435456 pixels.");

    // The limit is configurable.
    ReadLimits tiny;
    tiny.maxPixels = 0;
    auto refused = readImage(dir.file("small.png"), tiny);
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.error().message.find("over the limit of 0 pixels"), std::string::npos);
}

TEST(ImageIoBadInput, FailedWriteLeavesTheOldFileAndNoTemporary) {
    test::ScratchDir dir;
    Image old(8, 8, 3, PixelType::U8);
    toMat(old.view()).setTo(cv::Scalar(77, 77, 77));
    ASSERT_TRUE(writeImage(dir.file("keep.jpg"), old).ok());
    Image four(2, 2, 4, PixelType::U8);
    EXPECT_FALSE(writeImage(dir.file("keep.jpg"), four).ok());  // JPEG cannot hold 4 channels
    EXPECT_FALSE(writeImage(dir.file("x.bmpx"), four).ok());
    EXPECT_EQ(test::listFiles(dir.path()).size(), 1u);
    auto back = readImage(dir.file("keep.jpg"));
    ASSERT_TRUE(back.ok());
    EXPECT_NEAR(back->at<std::uint8_t>(0, 0), 77, 2);
}

TEST(AtomicFile, WriteReplacesAndLeavesNoTemporary) {
    test::ScratchDir dir;
    ASSERT_TRUE(writeFileAtomically(dir.file("a.json"), "one").ok());
    ASSERT_TRUE(writeFileAtomically(dir.file("a.json"), "two").ok());
    std::ifstream in(dir.file("a.json"));
    std::string s((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(s, "two");
    EXPECT_EQ(test::listFiles(dir.path()).size(), 1u);
    EXPECT_FALSE(writeFileAtomically(dir.file("no/such/dir/a.json"), "x").ok());
}

}  // namespace tl
