// FrameSink's writer threads: the files are the synchronous write's, whatever the thread count,
// every frame handed over is written by finish(), and an encoder's error reaches the render.
#include "core/io/frame_sink.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/io/image_io.h"
#include "core/io/video.h"
#include "core/color/transfer.h"
#include "support/test_support.h"

namespace tl {

namespace {
Image linearFrame(int f) {
    Image img(48, 32, 3, PixelType::Float);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 48; ++x)
            for (int c = 0; c < 3; ++c) img.at<float>(x, y, c) = float((x * 5 + y * 11 + c * 3 + f * 17) % 64) / 50.0f;
    return img;
}
}  // namespace

TEST(FrameSinkPipeline, SequenceFilesAreTheSameWithOneOrManyWriters) {
    test::ScratchDir dir;
    for (const char* ext : {"png", "exr"}) {
        for (int writers : {1, 4}) {
            OutputSettings o;
            o.writers = writers;
            const std::string pattern = dir.file(std::string("w") + std::to_string(writers) + "_%03d." + ext);
            auto sink = FrameSink::open(pattern, 48, 32, 24.0, o);
            ASSERT_TRUE(sink.ok());
            Image frame;
            for (int f = 0; f < 12; ++f) {
                frame = linearFrame(f);  // the caller reuses its buffer: the sink copied it
                ASSERT_TRUE((*sink)->write(f, frame.view()).ok());
            }
            ASSERT_TRUE((*sink)->finish().ok());
        }
        for (int f = 0; f < 12; ++f) {
            char a[64], b[64];
            std::snprintf(a, sizeof a, "w1_%03d.%s", f, ext);
            std::snprintf(b, sizeof b, "w4_%03d.%s", f, ext);
            auto one = readImage(dir.file(a)), four = readImage(dir.file(b));
            ASSERT_TRUE(one.ok() && four.ok()) << a;
            EXPECT_TRUE(identical(one->view(), four->view())) << a;
            Image expected = encodeForOutput(linearFrame(f).view(), dir.file(a));
            EXPECT_TRUE(identical(one->view(), expected.view())) << a;
        }
    }
}

TEST(FrameSinkPipeline, BandedEncodingEqualsTheWholeFrameArithmetic) {
    Image lin = linearFrame(3);
    Image whole = convert(lin.view(), PixelType::Float);
    encodeInPlace(whole.view(), ColorSpace::srgb());
    Image expected = convert(whole.view(), PixelType::U16);
    Image got;
    encodeForOutput(lin.view(), "x.png", got);
    EXPECT_TRUE(identical(got.view(), expected.view()));
    Image again = std::move(got);
    encodeForOutput(linearFrame(3).view(), "x.png", again);  // into the reused buffer
    EXPECT_TRUE(identical(again.view(), expected.view()));
}

TEST(FrameSinkPipeline, MovieFramesArriveInOrder) {
    test::ScratchDir dir;
    auto sink = FrameSink::open(dir.file("m.mkv"), 48, 32, 24.0);
    ASSERT_TRUE(sink.ok());
    for (int f = 0; f < 10; ++f) ASSERT_TRUE((*sink)->write(f, linearFrame(f).view()).ok());
    ASSERT_TRUE((*sink)->finish().ok());
    auto reader = VideoReader::open(dir.file("m.mkv"));
    ASSERT_TRUE(reader.ok()) << reader.error().message;
    for (int f = 0; f < 10; ++f) {
        auto got = (*reader)->read(f);
        ASSERT_TRUE(got.ok());
        Image expected = encodeForOutput(linearFrame(f).view(), dir.file("m.mkv"));
        // FFV1 is lossless; the reader gives what was encoded (16-bit RGB through the codec's
        // own colour planes), so compare loosely but strictly enough to tell frames apart.
        EXPECT_IMAGES_NEAR(convert(got->view(), PixelType::Float).view(), convert(expected.view(), PixelType::Float).view(), 0.01f)
            << f;
    }
}

TEST(FrameSinkPipeline, AWriterErrorReachesTheRender) {
    test::ScratchDir dir;
    const std::string pattern = dir.file("sub/f_%03d.png");
    OutputSettings o;
    o.writers = 2;
    auto sink = FrameSink::open(pattern, 48, 32, 24.0, o);
    ASSERT_TRUE(sink.ok());
    std::filesystem::remove_all(dir.path() / "sub");  // the folder goes away under the render
    Status last;
    for (int f = 0; f < 8 && last.ok(); ++f) last = (*sink)->write(f, linearFrame(f).view());
    Status end = (*sink)->finish();
    EXPECT_FALSE(last.ok() && end.ok());
    const Error& e = last.ok() ? end.error() : last.error();
    EXPECT_NE(e.message.find("f_0"), std::string::npos) << e.message;
}

}  // namespace tl
