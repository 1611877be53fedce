#include "core/io/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <filesystem>

#include "core/io/atomic_file.h"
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

std::optional<PixelType> fromOiio(OIIO::TypeDesc t) {
    switch (t.basetype) {
        case OIIO::TypeDesc::UINT8: return PixelType::U8;
        case OIIO::TypeDesc::UINT16: return PixelType::U16;
        case OIIO::TypeDesc::HALF: return PixelType::Half;
        case OIIO::TypeDesc::FLOAT: return PixelType::Float;
        default: return std::nullopt;
    }
}

OIIO::TypeDesc toOiio(PixelType t) {
    switch (t) {
        case PixelType::U8: return OIIO::TypeDesc::UINT8;
        case PixelType::U16: return OIIO::TypeDesc::UINT16;
        case PixelType::Half: return OIIO::TypeDesc::HALF;
        case PixelType::Float: return OIIO::TypeDesc::FLOAT;
    }
    return OIIO::TypeDesc::FLOAT;
}

/// The type read into memory for a file's stored type: the same where timelight has it,
/// otherwise the nearest wider one (u32/double → float, 1-bit/4-bit → u8, int16 → float).
PixelType memoryTypeFor(OIIO::TypeDesc t) {
    if (auto p = fromOiio(t)) return *p;
    if (t.basetype == OIIO::TypeDesc::INT8) return PixelType::U8;
    return PixelType::Float;
}

/// The sample type the format stores for a requested type.
PixelType fileTypeFor(const std::string& ext, PixelType want) {
    if (ext == "jpg" || ext == "jpeg") return PixelType::U8;
    if (ext == "png") return want == PixelType::U8 ? PixelType::U8 : PixelType::U16;
    if (ext == "exr") return want == PixelType::Float ? PixelType::Float : PixelType::Half;
    if (ext == "hdr") return PixelType::Float;
    return want;  // tiff holds all four
}

std::string oiioMessage(const std::string& m) {
    std::string s = m;
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    auto nl = s.find('\n');
    if (nl != std::string::npos) s = s.substr(0, nl);
    return s.empty() ? "unknown error" : s;
}

}  // namespace

bool isStillImagePath(const std::string& path) {
    std::string e = lowerExtension(path);
    return e == "png" || e == "tif" || e == "tiff" || e == "exr" || e == "jpg" || e == "jpeg" || e == "hdr";
}

Expected<ImageSpec> readImageSpec(const std::string& path) {
    // A device or FIFO would send OpenImageIO's format probe reading forever.
    if (Status s = checkRegularFile(path); !s) return s.error();
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) return Error::badInput(quoted(path) + ": not a readable image (" + oiioMessage(OIIO::geterror()) + ").");
    const OIIO::ImageSpec& s = in->spec();
    return ImageSpec{s.width, s.height, s.nchannels, memoryTypeFor(s.format)};
}

Expected<Image> readImage(const std::string& path, const ReadLimits& limits) {
    if (Status s = checkRegularFile(path); !s) return s.error();
    // Keep straight alpha as stored (OIIO would premultiply PNG/TIFF on read otherwise).
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) return Error::badInput(quoted(path) + ": not a readable image (" + oiioMessage(OIIO::geterror()) + ").");
    const OIIO::ImageSpec s = in->spec();
    if (s.width <= 0 || s.height <= 0 || s.depth > 1)
        return Error::badInput(quoted(path) + ": the image has no pixels or is a volume.");
    std::uint64_t pixels = std::uint64_t(s.width) * std::uint64_t(s.height);
    if (pixels > limits.maxPixels)
        return Error::badInput(quoted(path) + ": the header claims " + std::to_string(s.width) + "x" +
                               std::to_string(s.height) + " pixels, over the limit of " +
                               std::to_string(limits.maxPixels) + " pixels.");
    if (s.nchannels < 1) return Error::badInput(quoted(path) + ": the image has no channels.");
    int channels = std::min(s.nchannels, 4);  // extra channels (depth, ids) are not read
    PixelType type = memoryTypeFor(s.format);
    Image img(s.width, s.height, channels, type);
    ImageView v = img.view();
    if (!in->read_image(0, 0, 0, channels, toOiio(type), v.data(), OIIO::AutoStride,
                        static_cast<OIIO::stride_t>(v.stride()))) {
        return Error::badInput(quoted(path) + ": the image data is damaged or truncated (" +
                               oiioMessage(in->geterror()) + ").");
    }
    // libjpeg fills what a cut file is missing with grey, reports it and still succeeds: a
    // damaged file, not an image. (Other formats' readers report harmless warnings this way.)
    if (std::string(in->format_name()) == "jpeg" && in->has_error())
        return Error::badInput(quoted(path) + ": the image data is damaged or truncated (" +
                               oiioMessage(in->geterror()) + ").");
    in->close();
    std::string fmt = in->format_name();
    // EXR stores premultiplied colour; PNG, TIFF (as read here) and JPEG store straight colour.
    img.alphaAssociated = (fmt == "openexr") && (channels == 2 || channels == 4);
    return img;
}

Status writeImage(const std::string& path, ConstImageView image, bool alphaAssociated,
                  const ImageWriteOptions& options) {
    if (image.empty()) return Error::badInput(quoted(path) + ": refusing to write an empty image.");
    std::string ext = lowerExtension(path);
    if (!isStillImagePath(path))
        return Error::usage(quoted(path) + ": unknown image format '." + ext + "' (png, tif, exr, jpg, hdr).");
    bool jpeg = ext == "jpg" || ext == "jpeg";
    if ((jpeg && image.channels() != 1 && image.channels() != 3) || (ext == "hdr" && image.channels() != 3))
        return Error::badInput(quoted(path) + ": this format cannot hold " + std::to_string(image.channels()) +
                               " channels.");
    fs::path parent = fs::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
        return Error::badInput(quoted(path) + ": the folder " + quoted(parent.string()) + " does not exist.");

    PixelType fileType = fileTypeFor(ext, options.type.value_or(image.type()));
    // OpenImageIO encodes into memory and timelight writes the bytes: its file writers do not
    // all report a failed write (PNG went on, truncated, on a full disk) and libjpeg's calls
    // exit(); writeFileAtomically checks every write, fsyncs and renames.
    std::vector<unsigned char> encoded;
    OIIO::Filesystem::IOVecOutput proxy(encoded);
    auto out = OIIO::ImageOutput::create(path, &proxy);
    if (!out) return Error::internal(quoted(path) + ": no writer for this format (" + oiioMessage(OIIO::geterror()) + ").");
    OIIO::ImageSpec spec(image.width(), image.height(), image.channels(), toOiio(fileType));
    if (image.channels() == 4 || image.channels() == 2) spec.alpha_channel = image.channels() - 1;
    if (!alphaAssociated) spec.attribute("oiio:UnassociatedAlpha", 1);
    if (jpeg) spec.attribute("Compression", "jpeg:" + std::to_string(options.jpegQuality));
    if (ext == "exr") spec.attribute("compression", "zip");
    if (!out->open(path, spec)) return Error::badInput(quoted(path) + ": could not create the file (" + oiioMessage(out->geterror()) + ").");
    // Integer formats hold 0…1: clamp float data before OIIO quantizes it.
    Image clamped;
    ConstImageView src = image;
    if ((fileType == PixelType::U8 || fileType == PixelType::U16) &&
        (image.type() == PixelType::Float || image.type() == PixelType::Half)) {
        clamped = convert(image, fileType);
        src = clamped.view();
    }
    bool ok = out->write_image(toOiio(src.type()), src.data(), OIIO::AutoStride,
                               static_cast<OIIO::stride_t>(src.stride()));
    std::string err = ok ? "" : oiioMessage(out->geterror());
    ok = out->close() && ok;
    if (!ok) return Error::badInput(quoted(path) + ": writing failed (" + (err.empty() ? oiioMessage(out->geterror()) : err) + ").");
    out.reset();
    return writeFileAtomically(path, std::string_view(reinterpret_cast<const char*>(encoded.data()), encoded.size()));
}

}  // namespace tl
