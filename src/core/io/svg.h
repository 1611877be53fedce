#pragma once
// SVG drawings rasterized with librsvg (Debian's librsvg2, through cairo), so modes that take
// vector input (light painting's drawings, 2.3.3 "vector or bitmap images are supported") stay
// free of Qt. The drawing's own size (its viewBox, or width/height) is scaled to fit `width` ×
// `height` keeping its aspect ratio and centred, as an image viewer shows it; the result is
// straight (un-premultiplied) RGBA float, sRGB-encoded colour as the file states it, alpha the
// anti-aliased coverage.
#include <string>

#include "core/error.h"
#include "core/image/image.h"

namespace tl {

/// Rasterize the SVG file at `path` into a width × height RGBA float image. Errors: a missing
/// or unparsable file, a drawing with no size, a size of zero or above the read limits.
Expected<Image> rasterizeSvg(const std::string& path, int width, int height);

/// The same from SVG text in memory; `name` names it in messages.
Expected<Image> rasterizeSvgData(const std::string& svgText, int width, int height, const std::string& name);

}  // namespace tl
