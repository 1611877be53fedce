#include "core/document/output_settings.h"

#include "core/document/fields.h"
#include "core/io/exr_io.h"

namespace tl {

Expected<OutputSettings> readOutputSettings(const LoadedDocument& document) {
    OutputSettings out;
    const JsonLocation at = document.at("/output_settings");
    auto it = document.root.find("output_settings");
    if (it == document.root.end()) return out;
    const nlohmann::json& j = *it;
    if (!j.is_object()) return at.error("must be an object, found " + jsonTypeName(j) + ".");
    for (auto f = j.begin(); f != j.end(); ++f) {
        const std::string& key = f.key();
        const nlohmann::json& v = f.value();
        if (key == "png_level") {
            if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 9)
                return at.child(key).error("must be a whole number from 0 to 9, found " + jsonExcerpt(v) + ".");
            out.pngLevel = v.get<int>();
        } else if (key == "exr_compression") {
            if (!v.is_string() || !exr::isCompressionName(v.get<std::string>()))
                return at.child(key).error("must be one of none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab; found " +
                                           jsonExcerpt(v) + ".");
            out.exrCompression = v.get<std::string>();
        } else if (key == "writers") {
            if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 64)
                return at.child(key).error("must be a whole number from 0 (one per core) to 64, found " + jsonExcerpt(v) + ".");
            out.writers = v.get<int>();
        } else {
            return at.child(key).error("is not an output setting (png_level, exr_compression, writers).");
        }
    }
    return out;
}

Expected<std::unique_ptr<FrameSink>> openSink(const LoadedDocument& document, const std::string& path, int width,
                                              int height, double fps) {
    auto settings = readOutputSettings(document);
    if (!settings) return settings.error();
    return FrameSink::open(path, width, height, fps, *settings);
}

}  // namespace tl
