// Fuzz target: the movie reader (core/io/video.h, FFmpeg's demuxers and decoders). The first
// byte picks the container's extension, the rest is the file. Opening gives a reader or a clear
// error; a reader answers every frame asked for, out of order as an editor scrubs, with a frame
// of its stated size or a clear error.
#include <iterator>
#include <string>

#include "core/io/video.h"
#include "core/parallel.h"
#include "fuzz/fuzz_support.h"

namespace tl::fuzz {

int fuzzOne(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    static const char* const kExtensions[] = {"mp4", "mov", "mkv", "avi", "webm"};
    static const bool oneThread = (setThreadCount(1), true);  // reproducible decodes
    (void)oneThread;
    const std::string name = std::string("clip.") + kExtensions[data[0] % std::size(kExtensions)];
    const std::string path = scratchFile(name, data + 1, size - 1);
    ReadLimits limits;
    limits.maxPixels = std::uint64_t(1) << 20;  // as the image target: refused, not allocated
    auto reader = VideoReader::open(path, limits);
    if (!reader) {
        expectClearError(reader.error(), path);
        return 0;
    }
    const SourceInfo info = (*reader)->info();
    expect(info.width > 0 && info.height > 0 && std::uint64_t(info.width) * info.height <= limits.maxPixels,
           "a movie opened with a frame size outside the limit");
    expect(info.frameCount >= 0, "a negative frame count");
    const int last = info.frameCount - 1;
    for (int index : {0, last, last / 2, 1, 0, info.frameCount}) {
        auto frame = (*reader)->read(index);
        if (!frame) {
            expectClearError(frame.error(), path);
            continue;
        }
        expect(index >= 0 && index < info.frameCount, "frame " + std::to_string(index) + " out of range was read");
        expect(frame->width() == info.width && frame->height() == info.height && frame->channels() == info.channels,
               "a frame unlike the movie's stated size");
    }
    return 0;
}

}  // namespace tl::fuzz
