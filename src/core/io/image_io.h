#pragma once
// Stills through OpenImageIO: PNG and TIFF 8/16-bit, JPEG, EXR half/float, Radiance HDR.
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
#include <string>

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
};

Status writeImage(const std::string& path, ConstImageView image, bool alphaAssociated = false,
                  const ImageWriteOptions& options = {});
inline Status writeImage(const std::string& path, const Image& image, const ImageWriteOptions& options = {}) {
    return writeImage(path, image.view(), image.alphaAssociated, options);
}

/// True when OpenImageIO can write this extension (png, tif, tiff, exr, jpg, jpeg, hdr).
bool isStillImagePath(const std::string& path);

}  // namespace tl
