#pragma once
// PNG stills through libpng, without OpenImageIO (whose library chain costs more to load than a
// frame costs to render; see oiio_api.h). Reads what OpenImageIO read: 8 or 16 bits per sample
// as stored, palette and grey below 8 bits expanded to 8-bit, a tRNS chunk as an alpha channel,
// straight alpha; no gamma or colour conversion. Writes 1–4 channels of u8 or u16 with a chosen
// zlib level: the pixels are the same at every level, only the file's size and the time differ.
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image/image.h"
#include "core/io/limits.h"

namespace tl::png {

/// True when the file starts with the PNG signature.
bool hasSignature(const std::string& path);

Expected<ImageSpec> readSpec(const std::string& path);
Expected<Image> read(const std::string& path, const ReadLimits& limits);

/// The default zlib level of timelight's PNG output: 1, zlib's fastest level that compresses.
constexpr int kDefaultLevel = 1;

/// The PNG file of a u8 or u16 image with 1–4 channels (2: grey + alpha, 4: RGBA), into memory.
Expected<std::vector<unsigned char>> encode(ConstImageView image, int zlibLevel, const std::string& path);

}  // namespace tl::png
