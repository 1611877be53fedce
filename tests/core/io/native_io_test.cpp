// PNG through libpng and EXR through OpenEXR read what OpenImageIO reads, and write files it reads
// back the same; PNG and EXR never load the OpenImageIO module (each test runs in its own process).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/io/exr_io.h"
#include "core/io/image_io.h"
#include "core/io/oiio_api.h"
#include "core/io/png_io.h"
#include "support/test_support.h"

namespace tl {

namespace {
Image pattern(int w, int h, int ch, PixelType t) {
    Image f(w, h, ch, PixelType::Float);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < ch; ++c) f.at<float>(x, y, c) = float((x * 37 + y * 101 + c * 53) % 251) / 250.0f;
    return convert(f.view(), t);
}

/// The image as the OpenImageIO module reads it.
Image readThroughOiio(const std::string& path) {
    const TlOiioApi* api = oiioApi();
    EXPECT_NE(api, nullptr);
    struct Ctx { Image img; } ctx;
    TlOiioSpec spec{};
    char err[256] = "";
    auto alloc = [](void* c, const TlOiioSpec* s, int channels, std::ptrdiff_t* stride) -> void* {
        auto* x = static_cast<Ctx*>(c);
        x->img = Image(s->width, s->height, channels, static_cast<PixelType>(s->type));
        *stride = static_cast<std::ptrdiff_t>(x->img.stride());
        return x->img.view().data();
    };
    EXPECT_EQ(api->read_image(path.c_str(), alloc, &ctx, &spec, err, sizeof err), TL_OIIO_OK) << err;
    return std::move(ctx.img);
}
}  // namespace

TEST(NativeIo, PngAndExrNeverLoadOpenImageIO) {
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("a.png"), pattern(40, 30, 4, PixelType::U16)).ok());
    Image rgba = pattern(40, 30, 4, PixelType::Half);
    rgba.alphaAssociated = true;
    ASSERT_TRUE(writeImage(dir.file("a.exr"), rgba).ok());
    ASSERT_TRUE(writeImage(dir.file("y.exr"), pattern(40, 30, 1, PixelType::Float)).ok());
    ASSERT_TRUE(readImage(dir.file("a.png")).ok());
    ASSERT_TRUE(readImage(dir.file("a.exr")).ok());
    ASSERT_TRUE(readImageSpec(dir.file("y.exr")).ok());
    EXPECT_FALSE(oiioLoaded());
}

TEST(NativeIo, PngReadsWhatOpenImageIOReads) {
    test::ScratchDir dir;
    for (int ch = 1; ch <= 4; ++ch)
        for (PixelType t : {PixelType::U8, PixelType::U16}) {
            const std::string path = dir.file("p" + std::to_string(ch) + pixelTypeName(t) + ".png");
            ASSERT_TRUE(writeImage(path, pattern(33, 17, ch, t)).ok());
            auto native = readImage(path);
            ASSERT_TRUE(native.ok()) << native.error().message;
            Image viaOiio = readThroughOiio(path);
            EXPECT_TRUE(identical(native->view(), viaOiio.view())) << path;
            EXPECT_TRUE(identical(native->view(), pattern(33, 17, ch, t).view())) << path;
            EXPECT_FALSE(native->alphaAssociated);
        }
}

TEST(NativeIo, ExrReadsWhatOpenImageIOReads) {
    test::ScratchDir dir;
    for (int ch : {1, 3, 4})
        for (PixelType t : {PixelType::Half, PixelType::Float}) {
            const std::string path = dir.file("e" + std::to_string(ch) + pixelTypeName(t) + ".exr");
            Image img = pattern(33, 17, ch, t);
            img.alphaAssociated = ch == 4;
            ASSERT_TRUE(writeImage(path, img).ok());
            auto native = readImage(path);
            ASSERT_TRUE(native.ok()) << native.error().message;
            EXPECT_TRUE(identical(native->view(), readThroughOiio(path).view())) << path;
            EXPECT_TRUE(identical(native->view(), img.view())) << path;
            EXPECT_EQ(native->alphaAssociated, ch == 4);
        }
}

TEST(NativeIo, EveryExrCompressionIsReadBackAndLosslessOnesExactly) {
    test::ScratchDir dir;
    Image img = pattern(64, 48, 3, PixelType::Half);
    for (const char* c : {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"}) {
        ImageWriteOptions o;
        o.exrCompression = c;
        const std::string path = dir.file(std::string(c) + ".exr");
        ASSERT_TRUE(writeImage(path, img, o).ok()) << c;
        auto back = readImage(path);
        ASSERT_TRUE(back.ok()) << c;
        const std::string name = c;
        if (name == "none" || name == "rle" || name == "zips" || name == "zip" || name == "piz" || name == "pxr24")
            EXPECT_TRUE(identical(back->view(), img.view())) << c;  // pxr24 is lossless on half
        else  // lossy: B44 packs 4x4 blocks of this high-frequency pattern into ranges (0.114 worst)
            EXPECT_IMAGES_NEAR(convert(back->view(), PixelType::Float).view(), convert(img.view(), PixelType::Float).view(),
                               name.rfind("b44", 0) == 0 ? 0.15f : 0.05f)
                << c;
    }
    ImageWriteOptions bad;
    bad.exrCompression = "zlib";
    auto s = writeImage(dir.file("bad.exr"), img, bad);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("unknown EXR compression 'zlib'"), std::string::npos);
}

TEST(NativeIo, PngLevelsGiveTheSamePixels) {
    test::ScratchDir dir;
    Image img = pattern(120, 80, 3, PixelType::U16);
    std::uintmax_t size[10] = {};
    for (int level : {0, 1, 6, 9}) {
        ImageWriteOptions o;
        o.pngLevel = level;
        const std::string path = dir.file("l" + std::to_string(level) + ".png");
        ASSERT_TRUE(writeImage(path, img, o).ok());
        size[level] = std::filesystem::file_size(path);
        auto back = readImage(path);
        ASSERT_TRUE(back.ok());
        EXPECT_TRUE(identical(back->view(), img.view())) << level;
    }
    EXPECT_GT(size[0], 120u * 80u * 6u);  // stored: every sample plus the row filters
    EXPECT_LT(size[9], size[0]);
    ImageWriteOptions bad;
    bad.pngLevel = 10;
    EXPECT_FALSE(writeImage(dir.file("bad.png"), img, bad).ok());
}

TEST(NativeIo, TruncatedPngAndExrAreDamaged) {
    test::ScratchDir dir;
    for (const char* name : {"t.png", "t.exr"}) {
        Image img = pattern(64, 64, 3, std::string(name) == "t.png" ? PixelType::U16 : PixelType::Half);
        ImageWriteOptions o;
        o.exrCompression = "none";
        ASSERT_TRUE(writeImage(dir.file(name), img, o).ok());
        const auto full = std::filesystem::file_size(dir.file(name));
        std::filesystem::resize_file(dir.file(name), full / 2);
        auto r = readImage(dir.file(name));
        ASSERT_FALSE(r.ok()) << name;
        EXPECT_NE(r.error().message.find("damaged or truncated"), std::string::npos) << r.error().message;
    }
}

TEST(NativeIo, PngHeaderOverThePixelLimitIsRefusedBeforeAllocating) {
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("big.png"), pattern(200, 100, 3, PixelType::U8)).ok());
    ReadLimits limits;
    limits.maxPixels = 100 * 100;
    auto r = readImage(dir.file("big.png"), limits);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("200x100 pixels, over the limit of 10000"), std::string::npos) << r.error().message;
}

namespace {
/// Writes a 4×4 image to `path`, lets `edit` change the file's bytes, and returns the errors of
/// readImage and readImageSpec on the result.
template <class Edit>
std::vector<std::string> errorsAfterEditing(const std::string& path, PixelType type, Edit edit) {
    EXPECT_TRUE(writeImage(path, pattern(4, 4, 3, type)).ok());
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    edit(bytes);
    std::ofstream(path, std::ios::binary) << bytes;
    auto image = readImage(path);
    auto spec = readImageSpec(path);
    return {image ? "" : image.error().message, spec ? "" : spec.error().message};
}
}  // namespace

TEST(NativeIo, ExrAttributeClaimingMoreThanTheFileIsRefusedBeforeAllocating) {
    // Found by the image_reader fuzz target (tests/corpus/image_reader/): OpenEXR allocated the
    // 1.7 GB a 1 KB file's attribute claimed. OpenEXR's core library names the attribute.
    test::ScratchDir dir;
    const auto errors = errorsAfterEditing(dir.file("a.exr"), PixelType::Half, [](std::string& bytes) {
        const std::string attribute("compression\0compression\0", 24);
        const std::size_t at = bytes.find(attribute);
        ASSERT_NE(at, std::string::npos);
        bytes.replace(at + attribute.size(), 4, "\xff\xff\xff\x7f");  // 2^31 - 1 bytes
    });
    for (const std::string& message : errors)
        EXPECT_TRUE(message.find("the header is damaged (") != std::string::npos &&
                    message.find("compression") != std::string::npos) << message;
}

TEST(NativeIo, PngChunkClaimingMoreThanTheFileIsRefusedBeforeAllocating) {
    // Found by the image_reader fuzz target (tests/corpus/image_reader/): libpng allocated the
    // 2 GB a text chunk of a 439-byte file claimed. A cut image data chunk stays "truncated".
    test::ScratchDir dir;
    const auto errors = errorsAfterEditing(dir.file("a.png"), PixelType::U8, [](std::string& bytes) {
        const std::size_t iend = bytes.find("IEND");
        ASSERT_NE(iend, std::string::npos);
        bytes.insert(iend - 4, std::string("\x78\x00\x00\x00tEXtabc", 11));  // claims 2 GB, holds 3 bytes
    });
    for (const std::string& message : errors)
        EXPECT_NE(message.find("the header is damaged (its chunk \"tEXt\" claims 2013265920 bytes"), std::string::npos)
            << message;
}

}  // namespace tl
