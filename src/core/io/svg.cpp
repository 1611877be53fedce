#include "core/io/svg.h"

#include "core/io/regular_file.h"

#include <librsvg/rsvg.h>

#include <cairo.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/io/limits.h"

namespace tl {

namespace {

Expected<Image> rasterize(RsvgHandle* handle, int width, int height, const std::string& name) {
    if (width <= 0 || height <= 0 || static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) > defaultReadLimits().maxPixels)
        return Error::badInput(quoted(name) + ": cannot rasterize an SVG at " + std::to_string(width) + "x" +
                               std::to_string(height) + ".");
    gdouble w = 0, h = 0;
    if (!rsvg_handle_get_intrinsic_size_in_pixels(handle, &w, &h) || w <= 0 || h <= 0) {
        gboolean hasW = false, hasH = false, hasViewBox = false;
        RsvgLength lw{}, lh{};
        RsvgRectangle vb{};
        rsvg_handle_get_intrinsic_dimensions(handle, &hasW, &lw, &hasH, &lh, &hasViewBox, &vb);
        if (hasViewBox && vb.width > 0 && vb.height > 0) {
            w = vb.width;
            h = vb.height;
        } else {
            return Error::badInput(quoted(name) + ": the SVG has no size (no width/height and no viewBox).");
        }
    }
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
    if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(surface);
        return Error::internal(quoted(name) + ": cairo could not make a " + std::to_string(width) + "x" +
                               std::to_string(height) + " surface.");
    }
    cairo_t* cr = cairo_create(surface);
    const double scale = std::min(width / w, height / h);
    RsvgRectangle viewport{(width - w * scale) / 2.0, (height - h * scale) / 2.0, w * scale, h * scale};
    GError* err = nullptr;
    const bool ok = rsvg_handle_render_document(handle, cr, &viewport, &err);
    cairo_destroy(cr);
    cairo_surface_flush(surface);
    if (!ok) {
        std::string why = err ? err->message : "unknown error";
        if (err) g_error_free(err);
        cairo_surface_destroy(surface);
        return Error::badInput(quoted(name) + ": librsvg could not render the SVG (" + why + ").");
    }
    Image out(width, height, 4, PixelType::Float);
    const unsigned char* data = cairo_image_surface_get_data(surface);
    const int stride = cairo_image_surface_get_stride(surface);
    for (int y = 0; y < height; ++y) {
        const auto* src = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::size_t>(y) * stride);
        float* dst = out.row<float>(y);
        for (int x = 0; x < width; ++x) {
            const std::uint32_t p = src[x];  // premultiplied ARGB in native byte order
            const float a = ((p >> 24) & 0xff) / 255.0f;
            const float r = ((p >> 16) & 0xff) / 255.0f, g = ((p >> 8) & 0xff) / 255.0f, b = (p & 0xff) / 255.0f;
            const float inv = a > 0 ? 1.0f / a : 0.0f;
            dst[4 * x + 0] = std::min(1.0f, r * inv);
            dst[4 * x + 1] = std::min(1.0f, g * inv);
            dst[4 * x + 2] = std::min(1.0f, b * inv);
            dst[4 * x + 3] = a;
        }
    }
    cairo_surface_destroy(surface);
    return out;
}

}  // namespace

Expected<Image> rasterizeSvgData(const std::string& svgText, int width, int height, const std::string& name) {
    GError* err = nullptr;
    RsvgHandle* handle =
        rsvg_handle_new_from_data(reinterpret_cast<const guint8*>(svgText.data()), svgText.size(), &err);
    if (!handle) {
        std::string why = err ? err->message : "unknown error";
        if (err) g_error_free(err);
        return Error::badInput(quoted(name) + ": not a readable SVG (" + why + ").");
    }
    auto out = rasterize(handle, width, height, name);
    g_object_unref(handle);
    return out;
}

Expected<Image> rasterizeSvg(const std::string& path, int width, int height) {
    auto text = readRegularFile(path, std::uint64_t(64) << 20, "a drawing is under 64 MiB");
    if (!text) return text.error();
    return rasterizeSvgData(*text, width, height, path);
}

}  // namespace tl
