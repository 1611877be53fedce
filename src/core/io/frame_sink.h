#pragma once
// Where a render's frames go, chosen by the output path the user gave:
//   a still (.png .tif .exr .jpg .hdr)    one frame
//   a movie (.mp4 .mov .mkv)              frames in order, H.264 / ProRes / FFV1
//   a sequence pattern (out_%05d.exr)     one file per output frame number
// Frames arrive in linear light (float); the sink encodes them for the format: EXR and HDR stay
// linear (EXR as half), PNG/TIFF are sRGB 16-bit, JPEG sRGB 8-bit, movies Rec.709 (10-bit ProRes,
// 8-bit H.264, 16-bit FFV1). Every file appears atomically: a still or movie only when finish()
// succeeds, a sequence frame only when that frame is complete.
#include <memory>
#include <string>

#include "core/error.h"
#include "core/image/image.h"

namespace tl {

enum class OutputKind { Still, Movie, Sequence };

/// The kind of output a path names; a usage error for an unknown extension.
Expected<OutputKind> outputKindOf(const std::string& path);

class FrameSink {
public:
    static Expected<std::unique_ptr<FrameSink>> open(const std::string& path, int width, int height, double fps);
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

}  // namespace tl
