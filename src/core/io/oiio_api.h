#pragma once
// The C interface of timelight's OpenImageIO module (libtimelight-oiio.so, built from
// core/io/oiio/oiio_module.cpp). OpenImageIO links some 260 libraries on Debian (GDAL, DCMTK,
// OpenVDB, LibRaw, ...) and loading them costs more than half a second, so core/ reads and
// writes PNG and EXR itself (png_io.h, exr_io.h) and loads this module only for the other
// formats (TIFF, JPEG, HDR) and the rare PNG/EXR its own paths leave to it. The interface is
// plain C over caller-owned memory, so the module holds no copy of core/.
#include <cstddef>
#include <cstdint>
#include <string>

extern "C" {

/// Sample types, as tl::PixelType numbers them.
enum TlOiioType { TL_OIIO_U8 = 0, TL_OIIO_U16 = 1, TL_OIIO_HALF = 2, TL_OIIO_FLOAT = 3 };

struct TlOiioSpec {
    int width, height, depth, channels;  // channels as stored
    int type;                            // TlOiioType read into memory (the nearest wider type)
    char format[32];                     // OpenImageIO's format name: "png", "openexr", "jpeg", ...
};

/// read_image asks the caller for memory once the header is known: return the first row and its
/// stride in bytes for `channels` channels of `spec->type`, or null to stop (the caller has
/// recorded why).
typedef void* (*TlOiioAllocate)(void* ctx, const TlOiioSpec* spec, int channels, std::ptrdiff_t* stride);
/// encode_image hands over the encoded file.
typedef void (*TlOiioBytes)(void* ctx, const void* data, std::size_t size);

enum TlOiioStatus { TL_OIIO_OK = 0, TL_OIIO_CANNOT_OPEN = 1, TL_OIIO_REFUSED = 2, TL_OIIO_DAMAGED = 3,
                    TL_OIIO_NO_WRITER = 4 };

struct TlOiioWrite {
    int width, height, channels;
    int fileType;            // TlOiioType stored in the file
    int dataType;            // TlOiioType of `data`
    const void* data;
    std::ptrdiff_t stride;   // bytes per row
    int alphaAssociated;     // the data's alpha is premultiplied
    int jpegQuality;         // 1..100
    int pngLevel;            // zlib level 0..9
    const char* exrCompression;
};

struct TlOiioApi {
    int version;  // kTlOiioApiVersion
    /// Header only; `err` gets OpenImageIO's message on failure.
    int (*read_spec)(const char* path, TlOiioSpec* spec, char* err, std::size_t errSize);
    /// The first min(channels, 4) channels of subimage 0, alpha as stored.
    int (*read_image)(const char* path, TlOiioAllocate allocate, void* ctx, TlOiioSpec* spec, char* err,
                      std::size_t errSize);
    /// Encode into memory in the format named by the path's extension.
    int (*encode_image)(const char* path, const TlOiioWrite* image, TlOiioBytes sink, void* ctx, char* err,
                        std::size_t errSize);
    void (*set_threads)(int n);
};

constexpr int kTlOiioApiVersion = 1;

/// The module's one export.
const TlOiioApi* timelight_oiio_api();
}

namespace tl {

/// The module's interface, loaded on first use (beside the module or executable holding core/,
/// else from the build tree); null when it cannot be loaded, with the reason in *why.
const TlOiioApi* oiioApi(std::string* why = nullptr);
/// True once the module is loaded (tests: a PNG or EXR render never loads it).
bool oiioLoaded();
/// OpenImageIO's worker count, applied now or when the module loads (setThreadCount calls it).
void setOiioThreads(int n);

}  // namespace tl
