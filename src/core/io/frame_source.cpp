#include "core/io/frame_source.h"

#include <filesystem>

#include "core/io/image_io.h"
#include "core/io/sequence.h"
#include "core/io/video.h"

namespace tl {

namespace {

/// A single still as a one-frame clip; read once at open so a damaged file fails early.
class StillSource : public FrameSource {
public:
    static Expected<std::unique_ptr<FrameSource>> open(const std::string& path, const ReadLimits& limits) {
        auto img = readImage(path, limits);
        if (!img) return img.error();
        auto s = std::unique_ptr<StillSource>(new StillSource());
        s->m_info = SourceInfo{img->width(), img->height(), img->channels(), img->type(), 1, 0.0,
                               static_cast<int>(bytesPerSample(img->type()) * 8), "still"};
        s->m_image = std::move(*img);
        s->m_id = mediaIdentity(path);
        s->m_path = path;
        return std::unique_ptr<FrameSource>(std::move(s));
    }
    const SourceInfo& info() const override { return m_info; }
    const std::string& id() const override { return m_id; }
    Expected<Image> read(int index) override {
        if (index != 0)
            return Error::badInput(quoted(m_path) + ": a still has one frame; frame " + std::to_string(index) +
                                   " was asked for.");
        return m_image.clone();
    }

private:
    StillSource() = default;
    SourceInfo m_info;
    Image m_image;
    std::string m_id, m_path;
};

}  // namespace

Expected<std::unique_ptr<FrameSource>> openFrameSource(const std::string& path, const ReadLimits& limits) {
    if (Status s = checkSequenceSyntax(path); !s) return Error::badInput(s.error().message);
    if (isSequencePattern(path)) {
        auto s = ImageSequence::open(path, limits);
        if (!s) return s.error();
        return std::unique_ptr<FrameSource>(std::move(*s));
    }
    if (isMoviePath(path)) {
        auto v = VideoReader::open(path, limits);
        if (!v) return v.error();
        return std::unique_ptr<FrameSource>(std::move(*v));
    }
    if (isStillImagePath(path)) return StillSource::open(path, limits);
    if (!std::filesystem::exists(path)) return Error::badInput(quoted(path) + ": no such file.");
    return Error::badInput(quoted(path) +
                           ": not a known image, movie or sequence (png tif exr jpg hdr; mp4 mov mkv; name_%05d.exr).");
}

}  // namespace tl
