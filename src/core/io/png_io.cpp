#include "core/io/png_io.h"

#include "core/io/damaged_header.h"

#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace tl::png {

namespace {

struct FileCloser {
    void operator()(std::FILE* f) const { if (f) std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

/// libpng reports errors through longjmp: the message is kept here first.
struct ErrorState {
    char message[256] = "unknown error";
};

void onError(png_structp png, png_const_charp msg) {
    auto* state = static_cast<ErrorState*>(png_get_error_ptr(png));
    if (state) std::snprintf(state->message, sizeof state->message, "%s", msg);
    png_longjmp(png, 1);
}
void onWarning(png_structp, png_const_charp) {}

/// A read struct and its info, freed together.
struct Reader {
    png_structp png = nullptr;
    png_infop info = nullptr;
    ErrorState error;
    Reader() {
        png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, onError, onWarning);
        if (png) info = png_create_info_struct(png);
    }
    ~Reader() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

/// Sets up the transforms OpenImageIO applied and returns the spec of what will be read.
ImageSpec configure(png_structp png, png_infop info) {
    const int colorType = png_get_color_type(png, info);
    const int depth = png_get_bit_depth(png, info);
    if (colorType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (colorType == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    if (depth == 16) png_set_swap(png);  // PNG stores big-endian
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    ImageSpec spec;
    spec.width = static_cast<int>(png_get_image_width(png, info));
    spec.height = static_cast<int>(png_get_image_height(png, info));
    spec.channels = png_get_channels(png, info);
    spec.type = png_get_bit_depth(png, info) == 16 ? PixelType::U16 : PixelType::U8;
    return spec;
}

std::string notReadable(const std::string& path, const char* why) {
    return quoted(path) + ": not a readable image (" + why + ").";
}

/// An error when a chunk claims more bytes than the file holds after it (core/io/damaged_header.h):
/// libpng allocates a text chunk's claimed size whole (2 GB for a 439-byte file). Walks the
/// chunks' headers from the signature to IEND, then rewinds.
Status checkChunkSizes(std::FILE* f, const std::string& path) {
    if (std::fseek(f, 0, SEEK_END) != 0) return {};
    const long fileSize = std::ftell(f);
    Status result;
    for (long at = 8; at + 8 <= fileSize;) {
        unsigned char head[8];
        if (std::fseek(f, at, SEEK_SET) != 0 || std::fread(head, 1, 8, f) != 8) break;
        const std::int64_t claimed = std::int64_t(head[0]) << 24 | head[1] << 16 | head[2] << 8 | head[3];
        const std::string type(reinterpret_cast<const char*>(head + 4), 4);
        const std::int64_t remaining = fileSize - (at + 8);
        if (claimed + 4 > remaining) {  // the data and its CRC
            // Image data is streamed, not allocated: a cut one is a truncated file, libpng's to
            // report, as is a cut CRC.
            if (claimed > remaining && type != "IDAT")
                result = damagedHeader(path, "its chunk \"" + type + "\" claims " + std::to_string(claimed) +
                                                 " bytes; the file has " + std::to_string(remaining) + " more");
            break;
        }
        if (type == "IEND") break;
        at += 12 + static_cast<long>(claimed);
    }
    std::rewind(f);
    return result;
}

}  // namespace

bool hasSignature(const std::string& path) {
    File f(std::fopen(path.c_str(), "rb"));
    unsigned char sig[8];
    return f && std::fread(sig, 1, 8, f.get()) == 8 && png_sig_cmp(sig, 0, 8) == 0;
}

Expected<ImageSpec> readSpec(const std::string& path) {
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) return Error::badInput(notReadable(path, std::strerror(errno)));
    if (Status s = checkChunkSizes(f.get(), path); !s) return s.error();
    Reader r;
    if (!r.info) return Error::internal(quoted(path) + ": libpng could not start.");
    ImageSpec spec;
    if (setjmp(png_jmpbuf(r.png))) return Error::badInput(notReadable(path, r.error.message));
    png_init_io(r.png, f.get());
    png_read_info(r.png, r.info);
    spec = configure(r.png, r.info);
    return spec;
}

Expected<Image> read(const std::string& path, const ReadLimits& limits) {
    File f(std::fopen(path.c_str(), "rb"));
    if (!f) return Error::badInput(notReadable(path, std::strerror(errno)));
    if (Status s = checkChunkSizes(f.get(), path); !s) return s.error();
    Reader r;
    if (!r.info) return Error::internal(quoted(path) + ": libpng could not start.");
    // Declared before setjmp so that the longjmp back finds them as they were.
    Image img;
    std::vector<png_bytep> rows;
    volatile bool headerRead = false;
    if (setjmp(png_jmpbuf(r.png))) {
        if (!headerRead) return Error::badInput(notReadable(path, r.error.message));
        return Error::badInput(quoted(path) + ": the image data is damaged or truncated (" + r.error.message + ").");
    }
    png_init_io(r.png, f.get());
    png_set_user_limits(r.png, 0x7fffffff, 0x7fffffff);
    png_read_info(r.png, r.info);
    const ImageSpec spec = configure(r.png, r.info);
    headerRead = true;
    if (spec.width <= 0 || spec.height <= 0) return Error::badInput(quoted(path) + ": the image has no pixels or is a volume.");
    const std::uint64_t pixels = std::uint64_t(spec.width) * std::uint64_t(spec.height);
    if (pixels > limits.maxPixels)
        return Error::badInput(quoted(path) + ": the header claims " + std::to_string(spec.width) + "x" +
                               std::to_string(spec.height) + " pixels, over the limit of " +
                               std::to_string(limits.maxPixels) + " pixels.");
    img = Image::uninitialized(spec);
    rows.resize(static_cast<std::size_t>(spec.height));
    ImageView v = img.view();
    for (int y = 0; y < spec.height; ++y) rows[static_cast<std::size_t>(y)] = reinterpret_cast<png_bytep>(v.rowBytes(y));
    png_read_image(r.png, rows.data());
    png_read_end(r.png, nullptr);
    img.alphaAssociated = false;
    return img;
}

Expected<std::vector<unsigned char>> encode(ConstImageView image, int zlibLevel, const std::string& path) {
    if (image.type() != PixelType::U8 && image.type() != PixelType::U16)
        return Error::internal(quoted(path) + ": PNG holds 8 or 16-bit samples.");
    static const int kColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                      PNG_COLOR_TYPE_RGB_ALPHA};
    if (image.channels() < 1 || image.channels() > 4)
        return Error::badInput(quoted(path) + ": PNG cannot hold " + std::to_string(image.channels()) + " channels.");
    std::vector<unsigned char> out;
    ErrorState error;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, onError, onWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    struct Free {
        png_structp* p;
        png_infop* i;
        ~Free() { png_destroy_write_struct(p, i); }
    } freeLater{&png, &info};
    if (!info) return Error::internal(quoted(path) + ": libpng could not start.");
    if (setjmp(png_jmpbuf(png))) return Error::internal(quoted(path) + ": PNG encoding failed (" + error.message + ").");
    png_set_write_fn(
        png, &out,
        [](png_structp p, png_bytep data, png_size_t n) {
            auto* buf = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(p));
            buf->insert(buf->end(), data, data + n);
        },
        nullptr);
    const int depth = image.type() == PixelType::U16 ? 16 : 8;
    png_set_IHDR(png, info, static_cast<png_uint_32>(image.width()), static_cast<png_uint_32>(image.height()), depth,
                 kColorTypes[image.channels() - 1], PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, std::clamp(zlibLevel, 0, 9));
    // Level 0 stores; filtering then only costs time. Otherwise libpng's adaptive filter choice.
    if (zlibLevel == 0) png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    out.reserve(image.spec().rowBytes() * static_cast<std::size_t>(image.height()) / 2);
    png_write_info(png, info);
    if (depth == 16) png_set_swap(png);
    for (int y = 0; y < image.height(); ++y) png_write_row(png, reinterpret_cast<png_const_bytep>(image.rowBytes(y)));
    png_write_end(png, nullptr);
    return out;
}

}  // namespace tl::png
