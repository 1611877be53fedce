// Media identity for caches and the movie-extension test (declared in core/io/frame_source.h).
// A cache entry keyed by mediaIdentity() goes stale when the file is replaced or edited: the
// identity holds the absolute path, the size in bytes and the modification time in nanoseconds.
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include "core/io/frame_source.h"

namespace tl {

namespace fs = std::filesystem;

namespace {

// Containers FFmpeg demuxes that timelight treats as movies. GIF and still formats go to
// OpenImageIO instead, so they are deliberately absent.
constexpr std::array<std::string_view, 17> kMovieExtensions = {
    ".mp4", ".m4v", ".mov", ".qt", ".mkv", ".webm", ".avi", ".mxf", ".mpg",
    ".mpeg", ".ts", ".mts", ".m2ts", ".wmv", ".flv", ".ogv", ".3gp"};

}  // namespace

bool isMoviePath(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return std::find(kMovieExtensions.begin(), kMovieExtensions.end(), ext) != kMovieExtensions.end();
}

std::string mediaIdentity(const std::string& path) {
    std::error_code ec;
    fs::path abs = fs::absolute(path, ec);
    if (ec) abs = path;
    abs = abs.lexically_normal();
    std::string id = abs.string();
    auto size = fs::file_size(abs, ec);
    if (ec) return id + "|missing";
    auto mtime = fs::last_write_time(abs, ec);
    if (ec) return id + "|" + std::to_string(size);
    auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(mtime.time_since_epoch()).count();
    return id + "|" + std::to_string(size) + "|" + std::to_string(ns);
}

}  // namespace tl
