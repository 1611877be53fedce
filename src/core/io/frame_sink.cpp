#include "core/io/frame_sink.h"

#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "core/color/transfer.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "core/io/sequence.h"
#include "core/io/video.h"

namespace tl {

namespace fs = std::filesystem;

Expected<OutputKind> outputKindOf(const std::string& path) {
    if (Status s = checkSequenceSyntax(path); !s) return s.error();
    if (isSequencePattern(path)) {
        if (!isStillImagePath(path))
            return Error::usage(quoted(path) + ": a sequence pattern needs an image extension (.exr .png .tif .jpg).");
        return OutputKind::Sequence;
    }
    if (isMoviePath(path)) {
        std::string ext = fs::path(path).extension().string();
        if (ext != ".mp4" && ext != ".mov" && ext != ".mkv")
            return Error::usage(quoted(path) + ": movies are written as .mp4 (H.264), .mov (ProRes) or .mkv (FFV1).");
        return OutputKind::Movie;
    }
    if (isStillImagePath(path)) return OutputKind::Still;
    return Error::usage(quoted(path) + ": unknown output type (an image .png .tif .exr .jpg, a movie .mp4 .mov .mkv, or a pattern out_%05d.exr).");
}

Image encodeForOutput(ConstImageView linear, const std::string& path) {
    Image f = convert(linear, PixelType::Float);
    std::string ext = fs::path(path).extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".exr") return convert(f.view(), PixelType::Half);
    if (ext == ".hdr") return f;
    ColorSpace cs = isMoviePath(path) ? ColorSpace::rec709() : ColorSpace::srgb();
    encodeInPlace(f.view(), cs);
    PixelType t = (ext == ".jpg" || ext == ".jpeg" || ext == ".mp4") ? PixelType::U8 : PixelType::U16;
    return convert(f.view(), t);
}

namespace {

Status checkFolder(const std::string& path) {
    fs::path parent = fs::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
        return Error::badInput(quoted(path) + ": the folder " + quoted(parent.string()) + " does not exist.");
    return {};
}

class StillSink : public FrameSink {
public:
    explicit StillSink(std::string path) : FrameSink(OutputKind::Still), m_path(std::move(path)) {}
    Status write(int, ConstImageView linear) override {
        if (m_written) return Error::internal(quoted(m_path) + ": a still output takes one frame.");
        m_written = true;
        Image enc = encodeForOutput(linear, m_path);
        return writeImage(m_path, enc);
    }
    Status finish() override {
        if (!m_written) return Error::internal(quoted(m_path) + ": nothing was rendered.");
        return {};
    }

private:
    std::string m_path;
    bool m_written = false;
};

class SequenceSink : public FrameSink {
public:
    SequenceSink(std::string path, SequencePattern p) : FrameSink(OutputKind::Sequence), m_path(std::move(path)), m_pattern(std::move(p)) {}
    Status write(int frame, ConstImageView linear) override {
        std::string file = m_pattern.pathOf(frame);
        Image enc = encodeForOutput(linear, file);
        return writeImage(file, enc);
    }
    Status finish() override { return {}; }

private:
    std::string m_path;
    SequencePattern m_pattern;
};

class MovieSink : public FrameSink {
public:
    explicit MovieSink(std::unique_ptr<VideoWriter> w, std::string path)
        : FrameSink(OutputKind::Movie), m_writer(std::move(w)), m_path(std::move(path)) {}
    Status write(int, ConstImageView linear) override {
        Image enc = encodeForOutput(linear, m_path);
        if (enc.channels() == 1 || enc.channels() == 2) {
            // Movies hold colour: spread grey to RGB.
            Image rgb(enc.width(), enc.height(), 3, enc.type());
            cv::Mat src = toMat(enc.view());
            if (enc.channels() == 1) cv::cvtColor(src, toMat(rgb.view()), cv::COLOR_GRAY2RGB);
            else {
                std::vector<cv::Mat> parts;
                cv::split(src, parts);
                cv::merge(std::vector<cv::Mat>{parts[0], parts[0], parts[0]}, toMat(rgb.view()));
            }
            return m_writer->write(rgb.view());
        }
        return m_writer->write(enc.view());
    }
    Status finish() override { return m_writer->finish(); }

private:
    std::unique_ptr<VideoWriter> m_writer;
    std::string m_path;
};

}  // namespace

Expected<std::unique_ptr<FrameSink>> FrameSink::open(const std::string& path, int width, int height, double fps) {
    auto kind = outputKindOf(path);
    if (!kind) return kind.error();
    if (*kind == OutputKind::Sequence) {
        // A sequence is a folder's worth of files: its folder is made when missing (a still or a
        // movie into a folder that does not exist stays an error: more likely a typo).
        const fs::path parent = fs::path(path).parent_path();
        std::error_code ec;
        if (!parent.empty() && !fs::is_directory(parent, ec)) {
            fs::create_directories(parent, ec);
            if (ec) return Error::badInput(quoted(path) + ": could not create the folder " + quoted(parent.string()) + " (" + ec.message() + ").");
        }
    }
    if (Status s = checkFolder(path); !s) return s.error();
    switch (*kind) {
        case OutputKind::Still: return std::unique_ptr<FrameSink>(new StillSink(path));
        case OutputKind::Sequence:
            return std::unique_ptr<FrameSink>(new SequenceSink(path, *parseSequencePattern(path)));
        case OutputKind::Movie: {
            VideoWriteOptions o;
            o.fps = fps > 0 ? fps : 24.0;
            auto w = VideoWriter::create(path, width, height, o);
            if (!w) return w.error();
            return std::unique_ptr<FrameSink>(new MovieSink(std::move(*w), path));
        }
    }
    return Error::internal("unreachable output kind");
}

}  // namespace tl
