#include "core/io/image_io.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "core/io/atomic_file.h"
#include "core/io/exr_io.h"
#include "core/io/oiio_api.h"
#include "core/io/png_io.h"
#include "core/io/regular_file.h"

namespace tl {

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    if (!ext.empty()) ext.erase(0, 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

/// The sample type the format stores for a requested type.
PixelType fileTypeFor(const std::string& ext, PixelType want) {
    if (ext == "jpg" || ext == "jpeg") return PixelType::U8;
    if (ext == "png") return want == PixelType::U8 ? PixelType::U8 : PixelType::U16;
    if (ext == "exr") return want == PixelType::Float ? PixelType::Float : PixelType::Half;
    if (ext == "hdr") return PixelType::Float;
    return want;  // tiff holds all four
}

Expected<const TlOiioApi*> oiio(const std::string& path) {
    std::string why;
    const TlOiioApi* api = oiioApi(&why);
    if (!api) return Error::internal(quoted(path) + ": OpenImageIO is needed for this file and could not be loaded (" + why + ").");
    return api;
}

struct ReadTarget {
    const std::string* path;
    const ReadLimits* limits;
    Image image;
    std::optional<Error> refused;
};

void* allocateFor(void* ctx, const TlOiioSpec* s, int channels, std::ptrdiff_t* stride) {
    auto* t = static_cast<ReadTarget*>(ctx);
    const std::string& path = *t->path;
    if (s->width <= 0 || s->height <= 0 || s->depth > 1) {
        t->refused = Error::badInput(quoted(path) + ": the image has no pixels or is a volume.");
        return nullptr;
    }
    std::uint64_t pixels = std::uint64_t(s->width) * std::uint64_t(s->height);
    if (pixels > t->limits->maxPixels) {
        t->refused = Error::badInput(quoted(path) + ": the header claims " + std::to_string(s->width) + "x" +
                                     std::to_string(s->height) + " pixels, over the limit of " +
                                     std::to_string(t->limits->maxPixels) + " pixels.");
        return nullptr;
    }
    if (channels < 1) {
        t->refused = Error::badInput(quoted(path) + ": the image has no channels.");
        return nullptr;
    }
    t->image = Image(s->width, s->height, channels, static_cast<PixelType>(s->type));
    *stride = static_cast<std::ptrdiff_t>(t->image.stride());
    return t->image.view().data();
}

Expected<Image> readWithOiio(const std::string& path, const ReadLimits& limits) {
    auto api = oiio(path);
    if (!api) return api.error();
    ReadTarget target{&path, &limits, {}, std::nullopt};
    TlOiioSpec spec{};
    char err[512] = "";
    int rc = (*api)->read_image(path.c_str(), allocateFor, &target, &spec, err, sizeof err);
    if (rc == TL_OIIO_CANNOT_OPEN) return Error::badInput(quoted(path) + ": not a readable image (" + err + ").");
    if (rc == TL_OIIO_REFUSED) return *target.refused;
    if (rc != TL_OIIO_OK) return Error::badInput(quoted(path) + ": the image data is damaged or truncated (" + err + ").");
    // EXR stores premultiplied colour; PNG, TIFF (as read here) and JPEG store straight colour.
    const int channels = target.image.channels();
    target.image.alphaAssociated = std::string(spec.format) == "openexr" && (channels == 2 || channels == 4);
    return std::move(target.image);
}

}  // namespace

bool isStillImagePath(const std::string& path) {
    std::string e = lowerExtension(path);
    return e == "png" || e == "tif" || e == "tiff" || e == "exr" || e == "jpg" || e == "jpeg" || e == "hdr";
}

Expected<ImageSpec> readImageSpec(const std::string& path) {
    // A device or FIFO would send a format probe reading forever.
    if (Status s = checkRegularFile(path); !s) return s.error();
    if (png::hasSignature(path)) return png::readSpec(path);
    if (exr::hasSignature(path))
        if (auto spec = exr::readSpec(path)) return *spec;
    auto api = oiio(path);
    if (!api) return api.error();
    TlOiioSpec s{};
    char err[512] = "";
    if ((*api)->read_spec(path.c_str(), &s, err, sizeof err) != TL_OIIO_OK)
        return Error::badInput(quoted(path) + ": not a readable image (" + err + ").");
    return ImageSpec{s.width, s.height, s.channels, static_cast<PixelType>(s.type)};
}

Expected<Image> readImage(const std::string& path, const ReadLimits& limits) {
    if (Status s = checkRegularFile(path); !s) return s.error();
    // By content, as OpenImageIO chose its reader: a PNG named .jpg is still a PNG.
    if (png::hasSignature(path)) return png::read(path, limits);
    if (exr::hasSignature(path))
        if (auto img = exr::read(path, limits)) return std::move(*img);
    return readWithOiio(path, limits);
}

Expected<std::vector<unsigned char>> encodeImage(const std::string& path, ConstImageView image, bool alphaAssociated,
                                                 const ImageWriteOptions& options) {
    if (image.empty()) return Error::badInput(quoted(path) + ": refusing to write an empty image.");
    std::string ext = lowerExtension(path);
    if (!isStillImagePath(path))
        return Error::usage(quoted(path) + ": unknown image format '." + ext + "' (png, tif, exr, jpg, hdr).");
    bool jpeg = ext == "jpg" || ext == "jpeg";
    if ((jpeg && image.channels() != 1 && image.channels() != 3) || (ext == "hdr" && image.channels() != 3))
        return Error::badInput(quoted(path) + ": this format cannot hold " + std::to_string(image.channels()) +
                               " channels.");
    if (options.pngLevel < 0 || options.pngLevel > 9)
        return Error::usage(quoted(path) + ": the PNG zlib level is " + std::to_string(options.pngLevel) + "; it is 0 to 9.");
    if (!exr::isCompressionName(options.exrCompression))
        return Error::usage(quoted(path) + ": unknown EXR compression '" + options.exrCompression +
                            "' (none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab).");

    PixelType fileType = fileTypeFor(ext, options.type.value_or(image.type()));
    // Integer formats hold 0…1: clamp float data before it is quantized; EXR gets its file type.
    Image converted;
    ConstImageView src = image;
    const bool integerFile = fileType == PixelType::U8 || fileType == PixelType::U16;
    const bool floatData = image.type() == PixelType::Float || image.type() == PixelType::Half;
    if ((integerFile && floatData) || (ext == "png" && image.type() != fileType) ||
        (ext == "exr" && image.type() != fileType)) {
        converted = convert(image, fileType);
        src = converted.view();
    }
    const bool hasAlpha = image.channels() == 2 || image.channels() == 4;
    // PNG stores straight alpha and EXR premultiplied: the native writers take the data when it
    // is already so; a conversion of alpha is left to OpenImageIO, as before.
    if (ext == "png" && !(hasAlpha && alphaAssociated)) return png::encode(src, options.pngLevel, path);
    if (ext == "exr" && (!hasAlpha || alphaAssociated))
        if (auto bytes = exr::encode(src, options.exrCompression, path)) return std::move(*bytes);

    auto api = oiio(path);
    if (!api) return api.error();
    TlOiioWrite w{src.width(), src.height(), src.channels(), static_cast<int>(fileType), static_cast<int>(src.type()),
                  src.data(), static_cast<std::ptrdiff_t>(src.stride()), alphaAssociated ? 1 : 0, options.jpegQuality,
                  options.pngLevel, options.exrCompression.c_str()};
    std::vector<unsigned char> encoded;
    char err[512] = "";
    int rc = (*api)->encode_image(
        path.c_str(), &w,
        [](void* ctx, const void* data, std::size_t n) {
            auto* out = static_cast<std::vector<unsigned char>*>(ctx);
            out->assign(static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + n);
        },
        &encoded, err, sizeof err);
    if (rc == TL_OIIO_NO_WRITER) return Error::internal(quoted(path) + ": no writer for this format (" + err + ").");
    if (rc == TL_OIIO_CANNOT_OPEN) return Error::badInput(quoted(path) + ": could not create the file (" + err + ").");
    if (rc != TL_OIIO_OK) return Error::badInput(quoted(path) + ": writing failed (" + err + ").");
    return encoded;
}

Status writeImage(const std::string& path, ConstImageView image, bool alphaAssociated,
                  const ImageWriteOptions& options) {
    if (image.empty()) return Error::badInput(quoted(path) + ": refusing to write an empty image.");
    if (!isStillImagePath(path))
        return Error::usage(quoted(path) + ": unknown image format '." + lowerExtension(path) + "' (png, tif, exr, jpg, hdr).");
    fs::path parent = fs::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
        return Error::badInput(quoted(path) + ": the folder " + quoted(parent.string()) + " does not exist.");
    auto encoded = encodeImage(path, image, alphaAssociated, options);
    if (!encoded) return encoded.error();
    return writeFileAtomically(path, std::string_view(reinterpret_cast<const char*>(encoded->data()), encoded->size()));
}

}  // namespace tl
