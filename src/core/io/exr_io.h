#pragma once
// OpenEXR stills through the OpenEXR library, without OpenImageIO (see oiio_api.h). The files
// timelight reads this way are the ones it writes and most others: one part, scanline or tiled,
// channels Y, RGB or RGBA (half or float; a file mixing them reads as float). Anything else
// (other channel names, integer channels, deep data) returns nullopt, and the caller reads it
// through OpenImageIO as before. Values as stored, alpha premultiplied (EXR's convention).
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image/image.h"
#include "core/io/limits.h"

namespace tl::exr {

bool hasSignature(const std::string& path);

/// nullopt: the file is an EXR this reader leaves to OpenImageIO.
std::optional<Expected<ImageSpec>> readSpec(const std::string& path);
std::optional<Expected<Image>> read(const std::string& path, const ReadLimits& limits);

/// The compressions OpenEXR offers, by the names OpenImageIO and exrheader use: none, rle, zips,
/// zip (the default), piz, pxr24, b44, b44a, dwaa, dwab. False for any other name.
bool isCompressionName(const std::string& name);

/// An EXR file of a half or float image with 1 (Y), 3 (RGB) or 4 (RGBA, premultiplied)
/// channels, into memory; channel counts other than those return nullopt (the caller writes it
/// through OpenImageIO).
std::optional<Expected<std::vector<unsigned char>>> encode(ConstImageView image, const std::string& compression,
                                                           const std::string& path);

/// OpenEXR's own worker count for compressing and decompressing one file's lines.
void setThreads(int n);

}  // namespace tl::exr
