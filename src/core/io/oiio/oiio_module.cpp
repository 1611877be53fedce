// libtimelight-oiio.so: stills through OpenImageIO behind the C interface of core/io/oiio_api.h,
// loaded by core/ only when a format needs it (TIFF, JPEG, HDR, unusual PNG/EXR).
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/io/oiio_api.h"

namespace {

void setError(char* err, std::size_t size, const std::string& m) {
    std::string s = m;
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    auto nl = s.find('\n');
    if (nl != std::string::npos) s = s.substr(0, nl);
    if (s.empty()) s = "unknown error";
    if (size) std::snprintf(err, size, "%s", s.c_str());
}

int fromOiio(OIIO::TypeDesc t) {
    switch (t.basetype) {
        case OIIO::TypeDesc::UINT8: return TL_OIIO_U8;
        case OIIO::TypeDesc::UINT16: return TL_OIIO_U16;
        case OIIO::TypeDesc::HALF: return TL_OIIO_HALF;
        case OIIO::TypeDesc::FLOAT: return TL_OIIO_FLOAT;
        default: return -1;
    }
}

OIIO::TypeDesc toOiio(int t) {
    switch (t) {
        case TL_OIIO_U8: return OIIO::TypeDesc::UINT8;
        case TL_OIIO_U16: return OIIO::TypeDesc::UINT16;
        case TL_OIIO_HALF: return OIIO::TypeDesc::HALF;
        default: return OIIO::TypeDesc::FLOAT;
    }
}

/// The type read into memory for a file's stored type: the same where timelight has it,
/// otherwise the nearest wider one (u32/double → float, 1-bit/4-bit → u8, int16 → float).
int memoryTypeFor(OIIO::TypeDesc t) {
    int p = fromOiio(t);
    if (p >= 0) return p;
    if (t.basetype == OIIO::TypeDesc::INT8) return TL_OIIO_U8;
    return TL_OIIO_FLOAT;
}

std::unique_ptr<OIIO::ImageInput> openInput(const char* path) {
    // Keep straight alpha as stored (OIIO would premultiply PNG/TIFF on read otherwise).
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    return OIIO::ImageInput::open(path, &config);
}

void fill(TlOiioSpec* out, const OIIO::ImageSpec& s, const char* format) {
    out->width = s.width;
    out->height = s.height;
    out->depth = s.depth;
    out->channels = s.nchannels;
    out->type = memoryTypeFor(s.format);
    std::snprintf(out->format, sizeof out->format, "%s", format);
}

int readSpec(const char* path, TlOiioSpec* spec, char* err, std::size_t errSize) {
    auto in = openInput(path);
    if (!in) {
        setError(err, errSize, OIIO::geterror());
        return TL_OIIO_CANNOT_OPEN;
    }
    fill(spec, in->spec(), in->format_name());
    return TL_OIIO_OK;
}

int readImage(const char* path, TlOiioAllocate allocate, void* ctx, TlOiioSpec* spec, char* err, std::size_t errSize) {
    auto in = openInput(path);
    if (!in) {
        setError(err, errSize, OIIO::geterror());
        return TL_OIIO_CANNOT_OPEN;
    }
    const OIIO::ImageSpec s = in->spec();
    fill(spec, s, in->format_name());
    const int channels = std::min(s.nchannels, 4);  // extra channels (depth, ids) are not read
    std::ptrdiff_t stride = 0;
    void* data = allocate(ctx, spec, channels, &stride);
    if (!data) return TL_OIIO_REFUSED;
    if (!in->read_image(0, 0, 0, channels, toOiio(spec->type), data, OIIO::AutoStride, stride)) {
        setError(err, errSize, in->geterror());
        return TL_OIIO_DAMAGED;
    }
    // libjpeg fills what a cut file is missing with grey, reports it and still succeeds: a
    // damaged file, not an image. (Other formats' readers report harmless warnings this way.)
    if (std::string(in->format_name()) == "jpeg" && in->has_error()) {
        setError(err, errSize, in->geterror());
        return TL_OIIO_DAMAGED;
    }
    in->close();
    return TL_OIIO_OK;
}

int encodeImage(const char* path, const TlOiioWrite* image, TlOiioBytes sink, void* ctx, char* err, std::size_t errSize) {
    // OpenImageIO encodes into memory and timelight writes the bytes: its file writers do not
    // all report a failed write (PNG went on, truncated, on a full disk) and libjpeg's calls
    // exit(); the caller writes atomically, checking every write.
    std::vector<unsigned char> encoded;
    OIIO::Filesystem::IOVecOutput proxy(encoded);
    auto out = OIIO::ImageOutput::create(path, &proxy);
    if (!out) {
        setError(err, errSize, OIIO::geterror());
        return TL_OIIO_NO_WRITER;
    }
    const std::string format = out->format_name();
    OIIO::ImageSpec spec(image->width, image->height, image->channels, toOiio(image->fileType));
    if (image->channels == 4 || image->channels == 2) spec.alpha_channel = image->channels - 1;
    if (!image->alphaAssociated) spec.attribute("oiio:UnassociatedAlpha", 1);
    if (format == "jpeg") spec.attribute("Compression", "jpeg:" + std::to_string(image->jpegQuality));
    if (format == "openexr") spec.attribute("compression", image->exrCompression ? image->exrCompression : "zip");
    if (format == "png") spec.attribute("png:compressionLevel", image->pngLevel);
    if (!out->open(path, spec)) {
        setError(err, errSize, out->geterror());
        return TL_OIIO_CANNOT_OPEN;
    }
    bool ok = out->write_image(toOiio(image->dataType), image->data, OIIO::AutoStride, image->stride);
    std::string why = ok ? "" : out->geterror();
    ok = out->close() && ok;
    if (!ok) {
        setError(err, errSize, why.empty() ? out->geterror() : why);
        return TL_OIIO_DAMAGED;
    }
    out.reset();
    sink(ctx, encoded.data(), encoded.size());
    return TL_OIIO_OK;
}

void setThreads(int n) { OIIO::attribute("threads", n); }

const TlOiioApi kApi{kTlOiioApiVersion, readSpec, readImage, encodeImage, setThreads};

}  // namespace

extern "C" __attribute__((visibility("default"))) const TlOiioApi* timelight_oiio_api() { return &kApi; }
