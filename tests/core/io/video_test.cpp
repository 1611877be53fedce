// Movie I/O: frame-accurate random access on every container timelight writes, lossless FFV1
// round trips, deep ProRes, clips made by the ffmpeg program (B-frames, open GOPs, 10-bit), and
// clear errors for bad input. Frames carry their own index in big black/white blocks, which
// survive lossy compression, so a read can be checked without a reference decode.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "core/io/video.h"
#include "support/test_support.h"

namespace tl {
namespace {

using test::ScratchDir;
namespace fs = std::filesystem;

constexpr int kW = 320;
constexpr int kH = 180;
constexpr int kFrames = 120;
constexpr int kBits = 8;           // 2 rows of 4 blocks, 80 × 60 pixels each
constexpr int kBlockW = kW / 4;
constexpr int kBlockH = 60;

/// A frame whose top two thirds spell `index` in binary (block b white when bit b is set) and
/// whose bottom third is a ramp plus per-pixel detail that depends on the index, so a lossless
/// round trip is checked on values that differ in every bit.
Image makeFrame(int index, PixelType type, int channels = 3) {
    Image img(kW, kH, channels, type);
    const double maxV = type == PixelType::U8 ? 255.0 : 65535.0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (int c = 0; c < channels; ++c) {
                double v;
                if (y < 2 * kBlockH) {
                    int bit = (y / kBlockH) * 4 + x / kBlockW;
                    v = ((index >> bit) & 1) ? maxV : 0.0;
                } else {
                    std::uint32_t h = static_cast<std::uint32_t>(x * 7 + y * 13 + index * 31 + c * 101);
                    h = (h * 2654435761u) >> 8;
                    double ramp = x / double(kW - 1) * 0.75 * maxV;
                    v = std::min(maxV, ramp + (h % 4096) / 4096.0 * 0.25 * maxV);
                }
                if (c == 3) v = maxV - (x % 256) * (maxV / 255.0);  // alpha: its own ramp
                if (type == PixelType::U8)
                    img.at<std::uint8_t>(x, y, c) = static_cast<std::uint8_t>(v + 0.5);
                else
                    img.at<std::uint16_t>(x, y, c) = static_cast<std::uint16_t>(v + 0.5);
            }
    return img;
}

/// The index a frame spells, read from the middle of each block (any sample type).
int decodeIndex(ConstImageView v) {
    int index = 0;
    for (int bit = 0; bit < kBits; ++bit) {
        int bx = (bit % 4) * kBlockW, by = (bit / 4) * kBlockH;
        double sum = 0;
        int n = 0;
        for (int y = by + kBlockH / 4; y < by + 3 * kBlockH / 4; ++y)
            for (int x = bx + kBlockW / 4; x < bx + 3 * kBlockW / 4; ++x, ++n) sum += sampleAsFloat(v, x, y, 1);
        if (sum / n > 0.5) index |= 1 << bit;
    }
    return index;
}

Status writeClip(const std::string& path, int frames, PixelType type, int channels = 3,
                 const VideoWriteOptions& options = {}) {
    auto w = VideoWriter::create(path, kW, kH, options);
    if (!w) return w.error();
    for (int i = 0; i < frames; ++i)
        if (auto s = (*w)->write(makeFrame(i, type, channels)); !s) return s;
    return (*w)->finish();
}

/// 200 frame numbers from a fixed seed, starting with the last and the first frame, so they
/// hold backward and forward jumps of every size and repeats.
std::vector<int> randomFrames(int count, int n = 200) {
    std::vector<int> out = {count - 1, 0, 1, count - 1, count - 2, count / 2, count / 2 + 1, count / 2 - 1};
    std::mt19937 rng(20240611);
    std::uniform_int_distribution<int> pick(0, count - 1);
    while (static_cast<int>(out.size()) < n) out.push_back(pick(rng));
    return out;
}

bool hasFfmpegProgram() { return std::system("ffmpeg -version > /dev/null 2>&1") == 0; }

/// True when `message` names the file the way every message does.
bool namesFile(const std::string& message, const std::string& path) {
    return message.find(quoted(path)) != std::string::npos;
}

// ---------------------------------------------------------------------------------------------

struct ContainerCase {
    const char* ext;
    PixelType writtenType;
    PixelType readType;
    int bitDepth;
};

class VideoContainer : public ::testing::TestWithParam<ContainerCase> {};

TEST_P(VideoContainer, RandomReadsReturnTheFrameAskedFor) {
    const ContainerCase& cc = GetParam();
    ScratchDir dir;
    const std::string path = dir.file(std::string("clip") + cc.ext);
    ASSERT_TRUE(writeClip(path, kFrames, cc.writtenType).ok());
    ASSERT_EQ(test::listFiles(dir.path()).size(), 1u) << "a temporary file was left behind";

    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    const SourceInfo& info = (*r)->info();
    EXPECT_EQ(info.frameCount, kFrames);
    EXPECT_NEAR(info.fps, 24.0, 1e-9);
    EXPECT_EQ(info.width, kW);
    EXPECT_EQ(info.height, kH);
    EXPECT_EQ(info.channels, 3);
    EXPECT_EQ(info.type, cc.readType);
    EXPECT_EQ(info.bitDepth, cc.bitDepth);
    EXPECT_EQ((*r)->id(), mediaIdentity(path));

    for (int n : randomFrames(kFrames)) {
        auto img = (*r)->read(n);
        ASSERT_TRUE(img.ok()) << img.error().message;
        ASSERT_EQ(img->type(), cc.readType);
        ASSERT_EQ(decodeIndex(*img), n) << "asked for frame " << n;
    }
}

INSTANTIATE_TEST_SUITE_P(Containers, VideoContainer,
                         ::testing::Values(ContainerCase{".mp4", PixelType::U8, PixelType::U8, 8},
                                           ContainerCase{".mov", PixelType::U16, PixelType::U16, 10},
                                           ContainerCase{".mkv", PixelType::U8, PixelType::U8, 8}),
                         [](const auto& info) { return std::string(info.param.ext + 1); });

TEST(VideoReader, SequentialReadsMatchTheIndex) {
    ScratchDir dir;
    const std::string path = dir.file("seq.mp4");
    ASSERT_TRUE(writeClip(path, 60, PixelType::U8).ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    for (int n = 0; n < 60; ++n) {
        auto img = (*r)->read(n);
        ASSERT_TRUE(img.ok()) << img.error().message;
        ASSERT_EQ(decodeIndex(*img), n);
    }
}

TEST(VideoReader, RereadingAFrameGivesTheSamePixels) {
    ScratchDir dir;
    const std::string path = dir.file("again.mp4");
    ASSERT_TRUE(writeClip(path, 30, PixelType::U8).ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    auto a = (*r)->read(20);
    auto b = (*r)->read(20);  // the kept picture
    auto c = (*r)->read(21);
    auto d = (*r)->read(20);  // one back: a seek and a decode
    ASSERT_TRUE(a.ok() && b.ok() && c.ok() && d.ok());
    EXPECT_TRUE(identical(*a, *b));
    EXPECT_TRUE(identical(*a, *d));
    EXPECT_FALSE(identical(*a, *c));
}

TEST(VideoRoundTrip, Ffv1IsBitExactForU8) {
    ScratchDir dir;
    const std::string path = dir.file("u8.mkv");
    ASSERT_TRUE(writeClip(path, 10, PixelType::U8).ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ((*r)->info().type, PixelType::U8);
    for (int n : {9, 0, 5, 6, 2}) {
        auto img = (*r)->read(n);
        ASSERT_TRUE(img.ok()) << img.error().message;
        EXPECT_TRUE(identical(*img, makeFrame(n, PixelType::U8))) << "frame " << n;
    }
}

TEST(VideoRoundTrip, Ffv1IsBitExactForU16) {
    ScratchDir dir;
    const std::string path = dir.file("u16.mkv");
    ASSERT_TRUE(writeClip(path, 10, PixelType::U16).ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ((*r)->info().type, PixelType::U16);
    EXPECT_EQ((*r)->info().bitDepth, 16);
    for (int n : {3, 9, 0, 1}) {
        auto img = (*r)->read(n);
        ASSERT_TRUE(img.ok()) << img.error().message;
        EXPECT_TRUE(identical(*img, makeFrame(n, PixelType::U16))) << "frame " << n;
    }
}

TEST(VideoRoundTrip, Ffv1KeepsAlphaBitExact) {
    ScratchDir dir;
    const std::string path = dir.file("rgba.mkv");
    ASSERT_TRUE(writeClip(path, 4, PixelType::U8, 4).ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ((*r)->info().channels, 4);
    auto img = (*r)->read(2);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_TRUE(identical(*img, makeFrame(2, PixelType::U8, 4)));
}

TEST(VideoRoundTrip, FloatFramesAreAccepted) {
    ScratchDir dir;
    const std::string path = dir.file("float.mkv");
    auto w = VideoWriter::create(path, kW, kH);
    ASSERT_TRUE(w.ok()) << w.error().message;
    Image src = makeFrame(7, PixelType::U16);
    ASSERT_TRUE((*w)->write(convert(src, PixelType::Float)).ok());
    ASSERT_TRUE((*w)->finish().ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    auto img = (*r)->read(0);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_TRUE(identical(*img, src));  // u16 → float → u16 is exact
}

TEST(VideoRoundTrip, ProResReadsBackAsTenBitU16) {
    ScratchDir dir;
    const std::string path = dir.file("deep.mov");
    ASSERT_TRUE(writeClip(path, 3, PixelType::U16).ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ((*r)->info().type, PixelType::U16);
    EXPECT_EQ((*r)->info().bitDepth, 10);
    EXPECT_NE((*r)->info().description.find("prores"), std::string::npos) << (*r)->info().description;
    auto img = (*r)->read(1);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_EQ(decodeIndex(*img), 1);
}

TEST(VideoRoundTrip, ProResKeepsMoreThanEightBits) {
    // A gray ramp over 1024 code values: 8 bits would give at most 256 distinct levels.
    ScratchDir dir;
    const std::string path = dir.file("ramp.mov");
    Image ramp(kW, kH, 3, PixelType::U16);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (int c = 0; c < 3; ++c)
                ramp.at<std::uint16_t>(x, y, c) = static_cast<std::uint16_t>(16384 + x * 64 + (y % 4) * 16);
    auto w = VideoWriter::create(path, kW, kH);
    ASSERT_TRUE(w.ok()) << w.error().message;
    ASSERT_TRUE((*w)->write(ramp).ok());
    ASSERT_TRUE((*w)->finish().ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    auto img = (*r)->read(0);
    ASSERT_TRUE(img.ok()) << img.error().message;
    std::vector<std::uint16_t> levels;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) levels.push_back(img->at<std::uint16_t>(x, y, 1));
    std::sort(levels.begin(), levels.end());
    levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
    EXPECT_GT(levels.size(), 256u);
    // Gray has no chroma to lose in 4:2:2; what is left is 10-bit video-range quantization.
    EXPECT_IMAGES_NEAR(*img, ramp, 0.004f);
}

TEST(VideoRoundTrip, ProResKeepsFlatColours) {
    // Eight flat colours in bands 40 pixels wide: checks the colour matrix, the video range and
    // the 4:2:2 chroma away from the band edges.
    const std::uint16_t colours[8][3] = {{65535, 0, 0},     {0, 65535, 0},     {0, 0, 65535},     {65535, 65535, 0},
                                         {0, 65535, 65535}, {65535, 0, 65535}, {40000, 20000, 9000}, {3000, 30000, 50000}};
    Image src(kW, kH, 3, PixelType::U16);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (int c = 0; c < 3; ++c) src.at<std::uint16_t>(x, y, c) = colours[x / 40][c];
    ScratchDir dir;
    const std::string path = dir.file("colours.mov");
    auto w = VideoWriter::create(path, kW, kH);
    ASSERT_TRUE(w.ok()) << w.error().message;
    ASSERT_TRUE((*w)->write(src).ok());
    ASSERT_TRUE((*w)->finish().ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    auto img = (*r)->read(0);
    ASSERT_TRUE(img.ok()) << img.error().message;
    for (int band = 0; band < 8; ++band) {
        ConstImageView inner = img->view().crop(band * 40 + 8, 0, 24, kH);
        ConstImageView want = src.view().crop(band * 40 + 8, 0, 24, kH);
        EXPECT_IMAGES_NEAR(inner, want, 0.01f) << "band " << band;
    }
}

TEST(VideoRoundTrip, H264AtHighQualityIsClose) {
    ScratchDir dir;
    const std::string path = dir.file("h264.mp4");
    VideoWriteOptions o;
    o.chroma444 = true;
    o.crf = 4;
    ASSERT_TRUE(writeClip(path, 3, PixelType::U8, 3, o).ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_NE((*r)->info().description.find("yuv444p"), std::string::npos) << (*r)->info().description;
    auto img = (*r)->read(2);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_GT(test::psnr(*img, makeFrame(2, PixelType::U8)), 35.0);
}

// ---------------------------------------------------------------------------------------------
// Clips made by the ffmpeg program: random reads must equal a sequential decode, bit for bit.

struct ProgramClip {
    const char* name;
    const char* args;  // encoder arguments after the lavfi input
    PixelType type;
};

class ProgramMadeClip : public ::testing::TestWithParam<ProgramClip> {};

TEST_P(ProgramMadeClip, RandomReadsEqualASequentialDecode) {
    if (!hasFfmpegProgram()) GTEST_SKIP() << "the ffmpeg program is not installed";
    const ProgramClip& pc = GetParam();
    ScratchDir dir;
    const std::string path = dir.file(pc.name);
    const std::string cmd = "ffmpeg -nostdin -v error -y -f lavfi -i testsrc=size=320x180:rate=24 -frames:v 60 " +
                            std::string(pc.args) + " '" + path + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;

    auto seq = VideoReader::open(path);
    ASSERT_TRUE(seq.ok()) << seq.error().message;
    ASSERT_EQ((*seq)->info().frameCount, 60);
    EXPECT_NEAR((*seq)->info().fps, 24.0, 1e-9);
    EXPECT_EQ((*seq)->info().type, pc.type);
    std::vector<Image> frames;
    for (int n = 0; n < 60; ++n) {
        auto img = (*seq)->read(n);
        ASSERT_TRUE(img.ok()) << img.error().message;
        frames.push_back(std::move(*img));
    }
    // testsrc changes every frame; neighbouring frames must differ or the check proves nothing.
    EXPECT_FALSE(identical(frames[10], frames[11]));

    // Colour conversion agrees with the ffmpeg program's own. Not exactly: its chroma filter is
    // bicubic, timelight's deep path linear, and testsrc's colour edges are one pixel sharp
    // (measured 28.7 dB for 10-bit). ProResKeepsFlatColours pins the matrix and range.
    const bool deep = pc.type == PixelType::U16;
    const std::string raw = dir.file("frame7.rgb");
    const std::string dump = "ffmpeg -nostdin -v error -y -i '" + path + "' -vf 'select=eq(n\\,7)' -frames:v 1 -f rawvideo " +
                             "-pix_fmt " + (deep ? "rgb48le" : "rgb24") + " '" + raw + "'";
    ASSERT_EQ(std::system(dump.c_str()), 0) << dump;
    Image ref(320, 180, 3, pc.type);
    std::ifstream in(raw, std::ios::binary);
    for (int y = 0; y < 180; ++y) in.read(reinterpret_cast<char*>(ref.view().rowBytes(y)), ref.spec().rowBytes());
    ASSERT_TRUE(in.good()) << "short dump from " << dump;
    EXPECT_GT(test::psnr(frames[7], ref), deep ? 27.0 : 30.0);

    auto rnd = VideoReader::open(path);
    ASSERT_TRUE(rnd.ok()) << rnd.error().message;
    for (int n : randomFrames(60, 120)) {
        auto img = (*rnd)->read(n);
        ASSERT_TRUE(img.ok()) << img.error().message;
        ASSERT_TRUE(identical(*img, frames[n])) << "frame " << n;
    }
}

INSTANTIATE_TEST_SUITE_P(
    Ffmpeg, ProgramMadeClip,
    ::testing::Values(ProgramClip{"bframes.mp4", "-c:v libx264 -bf 3 -g 12 -pix_fmt yuv420p", PixelType::U8},
                      ProgramClip{"bframes.mkv", "-c:v libx264 -bf 3 -g 12 -pix_fmt yuv420p", PixelType::U8},
                      ProgramClip{"opengop.mov", "-c:v libx264 -bf 3 -g 12 -x264-params open-gop=1 -pix_fmt yuv420p",
                                  PixelType::U8},
                      ProgramClip{"tenbit.mp4", "-c:v libx264 -bf 2 -g 10 -pix_fmt yuv420p10le", PixelType::U16},
                      // AVI and raw H.264 carry no presentation times: the reader counts pictures.
                      ProgramClip{"mpeg4.avi", "-c:v mpeg4 -bf 0 -g 10 -q:v 4", PixelType::U8},
                      ProgramClip{"raw.h264", "-c:v libx264 -bf 3 -g 12 -pix_fmt yuv420p", PixelType::U8}),
    [](const auto& info) {
        std::string s = info.param.name;
        std::replace(s.begin(), s.end(), '.', '_');
        return s;
    });

// ---------------------------------------------------------------------------------------------
// Bad input: one clear sentence naming the file, never a crash.

TEST(VideoReaderErrors, MissingFileNamesTheFile) {
    ScratchDir dir;
    const std::string path = dir.file("absent.mp4");
    auto r = VideoReader::open(path);
    ASSERT_FALSE(r.ok());
    EXPECT_TRUE(namesFile(r.error().message, path)) << r.error().message;
    EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
}

TEST(VideoReaderErrors, TextFileNamedMp4IsRefused) {
    ScratchDir dir;
    const std::string path = dir.file("notes.mp4");
    std::ofstream(path) << "These are the director's notes, not a movie.\n";
    auto r = VideoReader::open(path);
    ASSERT_FALSE(r.ok());
    EXPECT_TRUE(namesFile(r.error().message, path)) << r.error().message;
    EXPECT_NE(r.error().message.find("FFmpeg"), std::string::npos) << r.error().message;
}

TEST(VideoReaderErrors, TruncatedMp4FailsCleanly) {
    ScratchDir dir;
    const std::string full = dir.file("full.mp4");
    ASSERT_TRUE(writeClip(full, 60, PixelType::U8).ok());
    const std::string path = dir.file("half.mp4");
    fs::copy_file(full, path);
    fs::resize_file(path, fs::file_size(path) / 2);

    auto r = VideoReader::open(path);
    if (!r.ok()) {
        EXPECT_TRUE(namesFile(r.error().message, path)) << r.error().message;
        return;
    }
    // The index sits at the front (faststart), so the file opens; the missing half must fail.
    int failures = 0;
    for (int n = 0; n < 60; ++n) {
        auto img = (*r)->read(n);
        if (!img.ok()) {
            ++failures;
            EXPECT_TRUE(namesFile(img.error().message, path)) << img.error().message;
        }
    }
    EXPECT_GT(failures, 0) << "half a file decoded as all 60 frames";
}

TEST(VideoReaderErrors, TruncatedFfv1FailsCleanly) {
    ScratchDir dir;
    const std::string full = dir.file("full.mkv");
    ASSERT_TRUE(writeClip(full, 20, PixelType::U8).ok());
    const std::string path = dir.file("half.mkv");
    fs::copy_file(full, path);
    fs::resize_file(path, fs::file_size(path) / 2);
    auto r = VideoReader::open(path);
    if (!r.ok()) {
        EXPECT_TRUE(namesFile(r.error().message, path)) << r.error().message;
        return;
    }
    EXPECT_LT((*r)->info().frameCount, 20);
    for (int n = (*r)->info().frameCount - 1; n >= 0; --n) {
        auto img = (*r)->read(n);
        if (!img.ok()) {
            EXPECT_TRUE(namesFile(img.error().message, path)) << img.error().message;
        }
    }
}

TEST(VideoReaderErrors, FramePastTheEndNamesTheFile) {
    ScratchDir dir;
    const std::string path = dir.file("short.mkv");
    ASSERT_TRUE(writeClip(path, 5, PixelType::U8).ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    for (int n : {5, -1, 1000}) {
        auto img = (*r)->read(n);
        ASSERT_FALSE(img.ok()) << "frame " << n;
        EXPECT_TRUE(namesFile(img.error().message, path)) << img.error().message;
        EXPECT_NE(img.error().message.find("out of range"), std::string::npos) << img.error().message;
    }
    EXPECT_TRUE((*r)->read(4).ok());  // the reader still works
}

TEST(VideoReaderErrors, FramesOverThePixelLimitAreRefused) {
    ScratchDir dir;
    const std::string path = dir.file("big.mkv");
    ASSERT_TRUE(writeClip(path, 2, PixelType::U8).ok());
    ReadLimits limits;
    limits.maxPixels = 1000;
    auto r = VideoReader::open(path, limits);
    ASSERT_FALSE(r.ok());
    EXPECT_TRUE(namesFile(r.error().message, path)) << r.error().message;
    EXPECT_NE(r.error().message.find("limit"), std::string::npos) << r.error().message;
}

// ---------------------------------------------------------------------------------------------
// Writing: nothing half-written under the final name.

/// Frames made on demand, as a FrameSource.
class PatternSource : public FrameSource {
public:
    explicit PatternSource(int frames) {
        m_info = {kW, kH, 3, PixelType::U8, frames, 24.0, 8, "pattern"};
    }
    const SourceInfo& info() const override { return m_info; }
    Expected<Image> read(int index) override { return makeFrame(index, PixelType::U8); }
    const std::string& id() const override { return m_id; }

private:
    SourceInfo m_info;
    std::string m_id = "pattern";
};

/// Cancels once `after` steps were reported, like a user pressing Ctrl+C mid-way.
class CancelAfter : public Progress {
public:
    explicit CancelAfter(int after) : m_after(after) {}

protected:
    void show(const std::string&, double) override {
        if (++m_steps > m_after) cancel();
    }

private:
    int m_after;
    int m_steps = 0;
};

TEST(VideoWriter, WriteVideoWritesEveryFrame) {
    ScratchDir dir;
    const std::string path = dir.file("all.mp4");
    PatternSource src(30);
    SilentProgress progress;
    auto s = writeVideo(path, src, {}, progress);
    ASSERT_TRUE(s.ok()) << s.error().message;
    ASSERT_EQ(test::listFiles(dir.path()), std::vector<fs::path>{fs::path(path)});
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ((*r)->info().frameCount, 30);
    auto img = (*r)->read(29);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_EQ(decodeIndex(*img), 29);
}

TEST(VideoWriter, CancelledWriteLeavesNoFile) {
    for (const char* name : {"cancel.mp4", "cancel.mov", "cancel.mkv"}) {
        ScratchDir dir;
        PatternSource src(40);
        CancelAfter progress(10);
        auto s = writeVideo(dir.file(name), src, {}, progress);
        ASSERT_FALSE(s.ok()) << name;
        EXPECT_EQ(s.error().kind, ErrorKind::Cancelled) << name;
        EXPECT_TRUE(test::listFiles(dir.path()).empty()) << name;
    }
}

TEST(VideoWriter, DestroyedBeforeFinishLeavesNoFile) {
    ScratchDir dir;
    {
        auto w = VideoWriter::create(dir.file("unfinished.mov"), kW, kH);
        ASSERT_TRUE(w.ok()) << w.error().message;
        for (int i = 0; i < 5; ++i) ASSERT_TRUE((*w)->write(makeFrame(i, PixelType::U8)).ok());
        EXPECT_EQ((*w)->framesWritten(), 5);
        EXPECT_EQ(test::listFiles(dir.path()).size(), 1u);  // the temporary file, while writing
        EXPECT_FALSE(fs::exists(dir.file("unfinished.mov")));
    }
    EXPECT_TRUE(test::listFiles(dir.path()).empty());
}

TEST(VideoWriter, FinishReplacesAnExistingFile) {
    ScratchDir dir;
    const std::string path = dir.file("again.mkv");
    ASSERT_TRUE(writeClip(path, 3, PixelType::U8).ok());
    ASSERT_TRUE(writeClip(path, 5, PixelType::U8).ok());
    auto r = VideoReader::open(path);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ((*r)->info().frameCount, 5);
    EXPECT_EQ(test::listFiles(dir.path()).size(), 1u);
}

TEST(VideoWriter, BadArgumentsAreRefused) {
    ScratchDir dir;
    auto w = VideoWriter::create(dir.file("clip.gif"), kW, kH);
    ASSERT_FALSE(w.ok());
    EXPECT_TRUE(namesFile(w.error().message, dir.file("clip.gif"))) << w.error().message;
    EXPECT_FALSE(VideoWriter::create(dir.file("odd.mp4"), 321, 180).ok());
    EXPECT_FALSE(VideoWriter::create(dir.file("missing/clip.mp4"), kW, kH).ok());

    auto ok = VideoWriter::create(dir.file("size.mkv"), kW, kH);
    ASSERT_TRUE(ok.ok()) << ok.error().message;
    auto s = (*ok)->write(Image(kW / 2, kH, 3, PixelType::U8));
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("320x180"), std::string::npos) << s.error().message;
    EXPECT_FALSE((*ok)->finish().ok());  // no frames
}

TEST(MediaIdentity, ChangesWhenTheFileChanges) {
    ScratchDir dir;
    const std::string path = dir.file("a.mp4");
    std::ofstream(path) << "one";
    const std::string first = mediaIdentity(path);
    EXPECT_NE(first.find(fs::absolute(path).string()), std::string::npos) << first;
    std::ofstream(path) << "three";
    EXPECT_NE(mediaIdentity(path), first);
}

TEST(MediaIdentity, MoviePathsAreKnownByExtension) {
    EXPECT_TRUE(isMoviePath("a/b/clip.mp4"));
    EXPECT_TRUE(isMoviePath("CLIP.MOV"));
    EXPECT_TRUE(isMoviePath("x.mkv"));
    EXPECT_TRUE(isMoviePath("x.webm"));
    EXPECT_FALSE(isMoviePath("x.exr"));
    EXPECT_FALSE(isMoviePath("shot_%05d.png"));
    EXPECT_FALSE(isMoviePath("mp4"));
}

}  // namespace
}  // namespace tl
