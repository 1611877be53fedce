#include "core/io/frame_sink.h"

#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <filesystem>
#include <mutex>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "core/color/transfer.h"
#include "core/io/exr_io.h"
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

void encodeForOutput(ConstImageView linear, const std::string& path, Image& out) {
    std::string ext = fs::path(path).extension().string();
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const bool linearOut = ext == ".exr" || ext == ".hdr";
    const PixelType t = ext == ".exr" ? PixelType::Half
                        : ext == ".hdr" ? PixelType::Float
                        : (ext == ".jpg" || ext == ".jpeg" || ext == ".mp4") ? PixelType::U8
                                                                              : PixelType::U16;
    ImageSpec spec = linear.spec();
    spec.type = t;
    if (out.spec() != spec) out = Image::uninitialized(spec);
    const ColorSpace cs = isMoviePath(path) ? ColorSpace::rec709() : ColorSpace::srgb();
    // In bands of rows: the float copy the transfer works in stays in cache, and no full-frame
    // temporary is made. Per sample it is the same arithmetic as a whole-frame pass.
    constexpr int kBand = 32;
    for (int y0 = 0; y0 < linear.height(); y0 += kBand) {
        const int rows = std::min(kBand, linear.height() - y0);
        ImageSpec bandSpec = linear.spec();
        bandSpec.height = rows;
        ConstImageView band(bandSpec, linear.rowBytes(y0), linear.stride());
        Image f = convert(band, PixelType::Float);
        if (!linearOut) encodeInPlace(f.view(), cs);
        Image enc = t == PixelType::Float ? std::move(f) : convert(f.view(), t);
        for (int y = 0; y < rows; ++y)
            std::memcpy(out.view().rowBytes(y0 + y), enc.view().rowBytes(y), spec.rowBytes());
    }
}

Image encodeForOutput(ConstImageView linear, const std::string& path) {
    Image out;
    encodeForOutput(linear, path, out);
    return out;
}

namespace {

Status checkFolder(const std::string& path) {
    fs::path parent = fs::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
        return Error::badInput(quoted(path) + ": the folder " + quoted(parent.string()) + " does not exist.");
    return {};
}

ImageWriteOptions writeOptions(const OutputSettings& o) {
    ImageWriteOptions w;
    w.pngLevel = o.pngLevel;
    w.exrCompression = o.exrCompression;
    return w;
}

class StillSink : public FrameSink {
public:
    StillSink(std::string path, const OutputSettings& o)
        : FrameSink(OutputKind::Still), m_path(std::move(path)), m_options(writeOptions(o)) {}
    Status write(int, ConstImageView linear) override {
        if (m_written) return Error::internal(quoted(m_path) + ": a still output takes one frame.");
        m_written = true;
        Image enc;
        encodeForOutput(linear, m_path, enc);
        return writeImage(m_path, enc.view(), enc.alphaAssociated, m_options);
    }
    Status finish() override {
        if (!m_written) return Error::internal(quoted(m_path) + ": nothing was rendered.");
        return {};
    }

private:
    std::string m_path;
    ImageWriteOptions m_options;
    bool m_written = false;
};

/// Frames handed over by write() and encoded on `workers` threads: each job gets a copy of the
/// frame in a buffer reused from earlier frames; at most `workers + 1` frames wait, so a render
/// faster than its encoder waits instead of filling memory. `encode` runs on a worker thread;
/// with one worker, jobs run in the order written (what a movie needs).
class WriterPool {
public:
    using Encode = std::function<Status(int frame, const Image& linear)>;
    WriterPool(int workers, Encode encode) : m_encode(std::move(encode)) {
        for (int i = 0; i < workers; ++i) m_threads.emplace_back([this] { work(); });
    }
    ~WriterPool() { (void)drain(); }  // a render that failed or was cancelled: its error is reported already

    Status push(int frame, ConstImageView linear) {
        std::unique_lock lock(m_mutex);
        m_changed.wait(lock, [&] { return m_jobs.size() <= m_threads.size() || m_error; });
        if (m_error) return *m_error;
        Image buffer;
        if (!m_free.empty()) {
            buffer = std::move(m_free.back());
            m_free.pop_back();
        }
        lock.unlock();
        if (buffer.spec() != linear.spec()) buffer = Image::uninitialized(linear.spec());
        copyPixels(linear, buffer.view());
        buffer.alphaAssociated = false;
        lock.lock();
        m_jobs.push_back(Job{frame, std::move(buffer)});
        m_changed.notify_all();
        return {};
    }

    /// Waits for every job; the first error, if any.
    Status drain() {
        std::unique_lock lock(m_mutex);
        m_stopping = true;
        m_changed.notify_all();
        lock.unlock();
        for (auto& t : m_threads)
            if (t.joinable()) t.join();
        m_threads.clear();
        if (m_error) return *m_error;
        return {};
    }

private:
    struct Job {
        int frame;
        Image linear;
    };

    void work() {
        std::unique_lock lock(m_mutex);
        for (;;) {
            m_changed.wait(lock, [&] { return !m_jobs.empty() || m_stopping; });
            if (m_jobs.empty()) return;
            Job job = std::move(m_jobs.front());
            m_jobs.pop_front();
            const bool failed = m_error.has_value();
            lock.unlock();
            Status s = failed ? Status{} : m_encode(job.frame, job.linear);
            lock.lock();
            if (!s && !m_error) m_error = s.error();
            m_free.push_back(std::move(job.linear));
            m_changed.notify_all();
        }
    }

    Encode m_encode;
    std::mutex m_mutex;
    std::condition_variable m_changed;
    std::deque<Job> m_jobs;
    std::vector<Image> m_free;
    std::vector<std::thread> m_threads;
    std::optional<Error> m_error;
    bool m_stopping = false;
};

int writerCount(const OutputSettings& o) {
    if (o.writers > 0) return o.writers;
    return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 8);
}

class SequenceSink : public FrameSink {
public:
    SequenceSink(std::string path, SequencePattern p, const OutputSettings& o)
        : FrameSink(OutputKind::Sequence), m_path(std::move(path)), m_pattern(std::move(p)), m_options(writeOptions(o)),
          m_pool(writerCount(o), [this](int frame, const Image& linear) { return encodeOne(frame, linear); }) {}
    Status write(int frame, ConstImageView linear) override { return m_pool.push(frame, linear); }
    Status finish() override { return m_pool.drain(); }

private:
    Status encodeOne(int frame, const Image& linear) {
        std::string file = m_pattern.pathOf(frame);
        thread_local Image enc;  // one encoded buffer per writer thread, reused frame to frame
        encodeForOutput(linear.view(), file, enc);
        return writeImage(file, enc.view(), false, m_options);
    }

    std::string m_path;
    SequencePattern m_pattern;
    ImageWriteOptions m_options;
    WriterPool m_pool;  // last: its threads stop before the members they use go
};

class MovieSink : public FrameSink {
public:
    MovieSink(std::unique_ptr<VideoWriter> w, std::string path)
        : FrameSink(OutputKind::Movie), m_writer(std::move(w)), m_path(std::move(path)),
          m_pool(1, [this](int, const Image& linear) { return encodeOne(linear); }) {}
    Status write(int frame, ConstImageView linear) override { return m_pool.push(frame, linear); }
    Status finish() override {
        if (Status s = m_pool.drain(); !s) return s;
        return m_writer->finish();
    }

private:
    /// On the pool's one thread, frames in the order written.
    Status encodeOne(const Image& linear) {
        encodeForOutput(linear.view(), m_path, m_enc);
        if (m_enc.channels() == 1 || m_enc.channels() == 2) {
            // Movies hold colour: spread grey to RGB.
            Image rgb(m_enc.width(), m_enc.height(), 3, m_enc.type());
            cv::Mat src = toMat(m_enc.view());
            if (m_enc.channels() == 1) cv::cvtColor(src, toMat(rgb.view()), cv::COLOR_GRAY2RGB);
            else {
                std::vector<cv::Mat> parts;
                cv::split(src, parts);
                cv::merge(std::vector<cv::Mat>{parts[0], parts[0], parts[0]}, toMat(rgb.view()));
            }
            return m_writer->write(rgb.view());
        }
        return m_writer->write(m_enc.view());
    }

    std::unique_ptr<VideoWriter> m_writer;
    std::string m_path;
    Image m_enc;
    WriterPool m_pool;  // last: its thread stops before the writer goes
};

}  // namespace

Expected<std::unique_ptr<FrameSink>> FrameSink::open(const std::string& path, int width, int height, double fps,
                                                     const OutputSettings& settings) {
    if (settings.pngLevel < 0 || settings.pngLevel > 9)
        return Error::badInput(quoted(path) + ": the PNG zlib level is " + std::to_string(settings.pngLevel) + "; it is 0 to 9.");
    if (!exr::isCompressionName(settings.exrCompression))
        return Error::badInput(quoted(path) + ": unknown EXR compression '" + settings.exrCompression + "'.");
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
        case OutputKind::Still: return std::unique_ptr<FrameSink>(new StillSink(path, settings));
        case OutputKind::Sequence:
            return std::unique_ptr<FrameSink>(new SequenceSink(path, *parseSequencePattern(path), settings));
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
