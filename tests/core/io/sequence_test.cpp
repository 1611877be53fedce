#include "core/io/sequence.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "core/io/image_io.h"
#include "support/test_support.h"

namespace tl {

TEST(SequencePattern, PrintfAndHashStylesParse) {
    auto p = parseSequencePattern("dir/shot_%05d.exr");
    ASSERT_TRUE(p);
    EXPECT_EQ(p->pathOf(1001), "dir/shot_01001.exr");
    auto h = parseSequencePattern("dir/shot.####.exr");
    ASSERT_TRUE(h);
    EXPECT_EQ(h->pathOf(7), "dir/shot.0007.exr");
    auto d = parseSequencePattern("f%d.png");
    ASSERT_TRUE(d);
    EXPECT_EQ(d->pathOf(12), "f12.png");
    EXPECT_FALSE(parseSequencePattern("dir%03d/plain.png"));  // only the file name holds a pattern
    EXPECT_FALSE(parseSequencePattern("plain.png"));
}

TEST(SequencePattern, AWidthBeyondAnIntIsAUsageErrorNotAnException) {
    // Found by the sequence_pattern fuzz target (tests/corpus/sequence_pattern/).
    EXPECT_FALSE(parseSequencePattern("out_%08888888882d.png"));
    const Status s = checkSequenceSyntax("out_%08888888882d.png");
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().kind, ErrorKind::Usage);
    EXPECT_EQ(parseSequencePattern("out_%009d.png")->padding, 9);
    EXPECT_EQ(parseSequencePattern("out_%00d.png")->padding, 0);
}

TEST(ImageSequence, AStrayFrameNumberedFarAwayIsAClearErrorNotABillionGaps) {
    test::ScratchDir dir;
    for (const char* name : {"f_0001.png", "f_999999999.png"}) std::ofstream(dir.file(name)) << "x";
    auto scan = scanSequence(*parseSequencePattern(dir.file("f_%04d.png")), "f_%04d.png");
    ASSERT_FALSE(scan);
    EXPECT_NE(scan.error().message.find("numbered from 1 to 999999999, more than 10000000 numbers"), std::string::npos)
        << scan.error().message;
}

TEST(SequencePattern, NumbersMatchTheirPaddingOnly) {
    auto p = *parseSequencePattern("s.####.png");
    EXPECT_EQ(p.numberOf("s.0042.png"), 42);
    EXPECT_EQ(p.numberOf("s.12345.png"), 12345);
    EXPECT_FALSE(p.numberOf("s.042.png"));
    EXPECT_FALSE(p.numberOf("s.00x2.png"));
    EXPECT_FALSE(p.numberOf("t.0042.png"));
}

TEST(ImageSequence, DiscoversFirstLastAndGapsFrom1001) {
    test::ScratchDir dir;
    for (int n : {1001, 1002, 1003, 1005, 1008}) {
        Image img(8, 4, 3, PixelType::U16);
        img.at<std::uint16_t>(0, 0) = static_cast<std::uint16_t>(n);
        ASSERT_TRUE(writeImage(dir.file("shot." + std::to_string(n) + ".png"), img).ok());
    }
    ASSERT_TRUE(writeImage(dir.file("other.1004.png"), Image(8, 4, 3, PixelType::U16)).ok());
    auto seq = ImageSequence::open(dir.file("shot.####.png"));
    ASSERT_TRUE(seq.ok()) << seq.error().message;
    const auto& s = (*seq)->scan();
    EXPECT_EQ(s.first, 1001);
    EXPECT_EQ(s.last, 1008);
    EXPECT_EQ(s.missing, (std::vector<int>{1004, 1006, 1007}));
    EXPECT_EQ((*seq)->info().frameCount, 8);
    EXPECT_EQ((*seq)->info().type, PixelType::U16);
    auto f4 = (*seq)->read(4);  // file 1005
    ASSERT_TRUE(f4.ok());
    EXPECT_EQ(f4->at<std::uint16_t>(0, 0), 1005);
    auto gap = (*seq)->read(3);
    ASSERT_FALSE(gap.ok());
    EXPECT_NE(gap.error().message.find("shot.1004.png"), std::string::npos);
    EXPECT_FALSE((*seq)->read(8).ok());
    EXPECT_FALSE((*seq)->read(-1).ok());
}

TEST(ImageSequence, ZeroBasedPrintfSequenceReadsInAnyOrder) {
    test::ScratchDir dir;
    for (int n = 0; n < 12; ++n) {
        Image img(4, 4, 1, PixelType::U8);
        img.at<std::uint8_t>(1, 1) = static_cast<std::uint8_t>(n * 10);
        ASSERT_TRUE(writeImage(dir.file("f_" + std::string(n < 10 ? "0000" : "000") + std::to_string(n) + ".png"), img).ok());
    }
    auto seq = openFrameSource(dir.file("f_%05d.png"));
    ASSERT_TRUE(seq.ok()) << seq.error().message;
    for (int n : {11, 0, 5, 4, 9, 1}) {
        auto f = (*seq)->read(n);
        ASSERT_TRUE(f.ok());
        EXPECT_EQ(f->at<std::uint8_t>(1, 1), n * 10);
    }
}

TEST(ImageSequence, TwoHundredRandomReadsOfA120FramePngSequenceAreExact) {
    // Each frame encodes its own number in its first pixels; reads in random order must get
    // exactly the frame asked for.
    test::ScratchDir dir;
    for (int n = 0; n < 120; ++n) {
        Image img(16, 9, 3, PixelType::U16);
        img.at<std::uint16_t>(0, 0, 0) = static_cast<std::uint16_t>(n * 521);
        img.at<std::uint16_t>(15, 8, 2) = static_cast<std::uint16_t>(65535 - n);
        char name[32];
        std::snprintf(name, sizeof name, "clip.%04d.png", 1001 + n);
        ASSERT_TRUE(writeImage(dir.file(name), img).ok());
    }
    auto seq = openFrameSource(dir.file("clip.####.png"));
    ASSERT_TRUE(seq.ok()) << seq.error().message;
    ASSERT_EQ((*seq)->info().frameCount, 120);
    std::mt19937 rng(20261212);
    std::uniform_int_distribution<int> pick(0, 119);
    for (int i = 0; i < 200; ++i) {
        int n = i == 0 ? 119 : i == 1 ? 0 : pick(rng);
        auto f = (*seq)->read(n);
        ASSERT_TRUE(f.ok());
        EXPECT_EQ(f->at<std::uint16_t>(0, 0, 0), n * 521);
        EXPECT_EQ(f->at<std::uint16_t>(15, 8, 2), 65535 - n);
    }
}

TEST(ImageSequence, NoFramesIsAClearError) {
    test::ScratchDir dir;
    auto seq = ImageSequence::open(dir.file("none_%04d.exr"));
    ASSERT_FALSE(seq.ok());
    EXPECT_NE(seq.error().message.find("no frames"), std::string::npos);
}

TEST(ImageSequence, AFrameOfAnotherSizeIsReported) {
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("m_0.png"), Image(8, 8, 3, PixelType::U8)).ok());
    ASSERT_TRUE(writeImage(dir.file("m_1.png"), Image(4, 8, 3, PixelType::U8)).ok());
    auto seq = ImageSequence::open(dir.file("m_%d.png"));
    ASSERT_TRUE(seq.ok());
    auto f = (*seq)->read(1);
    ASSERT_FALSE(f.ok());
    EXPECT_NE(f.error().message.find("unlike the sequence's first frame"), std::string::npos);
}

TEST(FrameSource, StillIsAOneFrameClip) {
    test::ScratchDir dir;
    ASSERT_TRUE(writeImage(dir.file("still.exr"), Image(5, 3, 4, PixelType::Half)).ok());
    auto src = openFrameSource(dir.file("still.exr"));
    ASSERT_TRUE(src.ok());
    EXPECT_EQ((*src)->info().frameCount, 1);
    EXPECT_TRUE((*src)->read(0).ok());
    EXPECT_FALSE((*src)->read(1).ok());
    EXPECT_FALSE(openFrameSource(dir.file("nothing.xyz")).ok());
}

}  // namespace tl
