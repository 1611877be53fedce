#pragma once
// A FrameSource gives random access to the frames of a clip by frame number 0…frameCount−1,
// in any order: a movie (core/io/video.h), a numbered image sequence (core/io/sequence.h) or a
// single still. Frames come back as stored (encoded values, the file's sample type); the
// document's colour-space tag says how to linearize them.
#include <memory>
#include <string>

#include "core/error.h"
#include "core/image/image.h"
#include "core/io/limits.h"

namespace tl {

struct SourceInfo {
    int width = 0;
    int height = 0;
    int channels = 0;
    PixelType type = PixelType::U8;
    int frameCount = 0;
    double fps = 0.0;        // 0 for stills and sequences without a rate
    int bitDepth = 8;        // of the stored samples (10 for 10-bit video)
    std::string description; // e.g. "h264 yuv420p", "png sequence 1001-1120"
};

class FrameSource {
public:
    virtual ~FrameSource() = default;
    virtual const SourceInfo& info() const = 0;
    /// Frame `index` (0-based); an error for an index out of range or an undecodable frame.
    virtual Expected<Image> read(int index) = 0;
    /// Identifies the media for caches: path plus size and modification time.
    virtual const std::string& id() const = 0;
};

/// Open a movie (.mp4 .mov .mkv .avi .webm ...), a sequence pattern (shot_%05d.exr, shot.####.exr)
/// or a single image (a one-frame source).
Expected<std::unique_ptr<FrameSource>> openFrameSource(const std::string& path,
                                                       const ReadLimits& limits = defaultReadLimits());

/// True when the path names a movie container by its extension.
bool isMoviePath(const std::string& path);

/// A stable identity for caches: absolute path, size and modification time.
std::string mediaIdentity(const std::string& path);

}  // namespace tl
