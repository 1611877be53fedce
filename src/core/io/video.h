#pragma once
// Movies through FFmpeg's libraries.
//
// VideoReader: frame-accurate random access by frame number. On open it scans the packets once
// (no decoding) to index every frame's presentation time and the key frames, so frame n is the
// n-th frame in presentation order whatever the container's timestamps; read(n) seeks to the
// key frame at or before n only when n is behind the decoder or beyond the next key frame, and
// otherwise decodes forward. Frames come back as RGB: u8 for 8-bit sources, u16 (full 16-bit
// range) for deeper ones (10-bit), RGBA when the codec carries alpha.
//
// VideoWriter: H.264 in .mp4 (libx264, yuv420p or yuv444p), ProRes 422 HQ in .mov (prores_ks,
// 10-bit), FFV1 in .mkv (lossless, rgb or 16-bit). It writes to a temporary file beside the
// target and renames it on finish(); a writer destroyed before finish() (an error, Ctrl+C)
// removes the temporary file, so no half-written movie appears under the final name.
#include <memory>
#include <string>

#include "core/error.h"
#include "core/io/frame_source.h"
#include "core/progress.h"

namespace tl {

class VideoReader : public FrameSource {
public:
    static Expected<std::unique_ptr<VideoReader>> open(const std::string& path,
                                                       const ReadLimits& limits = defaultReadLimits());
    ~VideoReader() override;
    const SourceInfo& info() const override;
    Expected<Image> read(int index) override;
    const std::string& id() const override;

private:
    struct Impl;
    explicit VideoReader(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

enum class VideoCodec { Auto, H264, ProRes, FFV1 };

struct VideoWriteOptions {
    VideoCodec codec = VideoCodec::Auto;  // Auto: by extension (.mp4 H.264, .mov ProRes, .mkv FFV1)
    double fps = 24.0;
    int crf = 16;                         // H.264 quality (0 = lossless)
    bool chroma444 = false;               // H.264: yuv444p instead of yuv420p
};

class VideoWriter {
public:
    /// Frames must be width × height, 3 or 4 channels, u8, u16 or float (encoded, 0…1).
    static Expected<std::unique_ptr<VideoWriter>> create(const std::string& path, int width, int height,
                                                         const VideoWriteOptions& options = {});
    ~VideoWriter();
    Status write(ConstImageView frame);
    /// Flush the encoder, close the file and move it to its final name.
    Status finish();
    int framesWritten() const;

private:
    struct Impl;
    explicit VideoWriter(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

/// Write every frame of a source to a movie, with progress and cancel.
Status writeVideo(const std::string& path, FrameSource& source, const VideoWriteOptions& options,
                  Progress& progress);

}  // namespace tl
