#pragma once
// Stills: PNG and TIFF 8/16-bit, JPEG, EXR half/float, Radiance HDR. PNG goes through libpng
// (png_io.h) and EXR through OpenEXR (exr_io.h); the other formats, and the rare PNG or EXR those
// paths leave out, through OpenImageIO, whose module is loaded on first use (oiio_api.h).
//
// readImage keeps what the file stores: its sample type (u8, u16, half, float), values above
// 1.0, and its alpha as stored — premultiplied for EXR (alphaAssociated = true), straight for
// PNG/TIFF/JPEG (alphaAssociated = false); no colour conversion. A header whose width × height
// exceeds the pixel limit is refused before anything is allocated.
//
// writeImage writes atomically (temporary file, fsync, rename): on any error nothing appears
// under the final name and an existing file is kept. Sample types the format cannot hold are
// converted (float → u16 PNG, anything → u8 JPEG, integers → half EXR), clamping to 0…1 for
// integer formats; straight alpha is written as straight alpha.
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image/image.h"
#include "core/io/limits.h"

namespace tl {

Expected<Image> readImage(const std::string& path, const ReadLimits& limits = defaultReadLimits());

/// Width, height, channels and type from the header only.
Expected<ImageSpec> readImageSpec(const std::string& path);

struct ImageWriteOptions {
    /// Sample type in the file; nullopt: the image's own when the format holds it, else the
    /// nearest one it does (PNG u16 for half/float, EXR half for integers, JPEG u8).
    std::optional<PixelType> type;
    int jpegQuality = 95;
    /// zlib level of PNG files, 0 (store) … 9; the pixels are the same at every level.
    int pngLevel = 1;
    /// EXR compression by its OpenEXR name (exr::isCompressionName); zip is lossless.
    std::string exrCompression = "zip";
};

Status writeImage(const std::string& path, ConstImageView image, bool alphaAssociated = false,
                  const ImageWriteOptions& options = {});
inline Status writeImage(const std::string& path, const Image& image, const ImageWriteOptions& options = {}) {
    return writeImage(path, image.view(), image.alphaAssociated, options);
}

/// The file writeImage would write, in memory (writeImage is this and writeFileAtomically): the
/// media pipeline encodes on its writer threads with it.
Expected<std::vector<unsigned char>> encodeImage(const std::string& path, ConstImageView image, bool alphaAssociated = false,
                                                 const ImageWriteOptions& options = {});

/// True when timelight can write this extension (png, tif, tiff, exr, jpg, jpeg, hdr).
bool isStillImagePath(const std::string& path);

}  // namespace tl
