#pragma once
// Where a render's frames go, chosen by the output path the user gave:
//   a still (.png .tif .exr .jpg .hdr)    one frame
//   a movie (.mp4 .mov .mkv)              frames in order, H.264 / ProRes / FFV1
//   a sequence pattern (out_%05d.exr)     one file per output frame number
// Frames arrive in linear light (float); the sink encodes them for the format: EXR and HDR stay
// linear (EXR as half), PNG/TIFF are sRGB 16-bit, JPEG sRGB 8-bit, movies Rec.709 (10-bit ProRes,
// 8-bit H.264, 16-bit FFV1). Every file appears atomically: a still or movie only when finish()
// succeeds, a sequence frame only when that frame is complete.
//
// Encoding runs behind the render: write() copies the frame into one of a few reused buffers and
// returns; writer threads encode and write (a sequence's frames on several threads at once, a
// movie's on one, in order), so compute and encoding overlap. An error of a frame is returned by
// a later write() or by finish(); every frame handed to write() is written before finish()
// returns. The pixels written are the same as a synchronous write's, whatever the thread count.
#include <memory>
#include <string>

#include "core/error.h"
#include "core/image/image.h"

namespace tl {

enum class OutputKind { Still, Movie, Sequence };

/// How outputs are encoded: the project's "output_settings" (core/document/output_settings.h).
struct OutputSettings {
    int pngLevel = 1;                   // zlib level 0…9 (1: fast; the pixels are the same at any)
    std::string exrCompression = "zip"; // an OpenEXR compression name (exr::isCompressionName)
    int writers = 0;                    // encoder threads of a sequence; 0: one per core (at most 8)
};

/// The kind of output a path names; a usage error for an unknown extension.
Expected<OutputKind> outputKindOf(const std::string& path);

class FrameSink {
public:
    static Expected<std::unique_ptr<FrameSink>> open(const std::string& path, int width, int height, double fps,
                                                     const OutputSettings& settings = {});
    virtual ~FrameSink() = default;
    OutputKind kind() const { return m_kind; }
    /// `frame` is the output frame number (names the file of a sequence); image is linear float.
    virtual Status write(int frame, ConstImageView linear) = 0;
    virtual Status finish() = 0;

protected:
    explicit FrameSink(OutputKind k) : m_kind(k) {}

private:
    OutputKind m_kind;
};

/// Encode linear float for a file type: EXR/HDR keep linear, others sRGB (movies Rec.709).
Image encodeForOutput(ConstImageView linear, const std::string& path);
/// The same into `out`, reusing its memory when it already has the right size and type.
void encodeForOutput(ConstImageView linear, const std::string& path, Image& out);

}  // namespace tl
