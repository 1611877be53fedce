// Fuzz target: the still reader (core/io/image_io.h: libpng, OpenEXR, and OpenImageIO for the
// rest). The first byte picks the file's extension, the rest is the file. readImage and
// readImageSpec give an image (its header's size, within the pixel limit) or a clear error.
#include <iterator>
#include <string>

#include "core/io/image_io.h"
#include "fuzz/fuzz_support.h"

namespace tl::fuzz {

int fuzzOne(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    static const char* const kExtensions[] = {"png", "exr", "jpg", "tif", "hdr"};
    const std::string name = std::string("still.") + kExtensions[data[0] % std::size(kExtensions)];
    const std::string path = scratchFile(name, data + 1, size - 1);
    // A small limit: a header claiming many pixels is refused, not allocated (the same check at
    // any limit), and the fuzzer's memory stays small.
    ReadLimits limits;
    limits.maxPixels = std::uint64_t(1) << 20;
    const Expected<ImageSpec> spec = readImageSpec(path);
    if (!spec) expectClearError(spec.error(), path);
    const Expected<Image> image = readImage(path, limits);
    if (!image) {
        expectClearError(image.error(), path);
        return 0;
    }
    expect(image->width() > 0 && image->height() > 0 && image->channels() > 0, "an image without pixels");
    expect(std::uint64_t(image->width()) * std::uint64_t(image->height()) <= limits.maxPixels,
           "an image over the pixel limit");
    expect(spec.ok(), "readImage reads a file whose header readImageSpec refuses");
    expect(spec->width == image->width() && spec->height == image->height(),
           "readImageSpec and readImage disagree on the size");
    return 0;
}

}  // namespace tl::fuzz
