#include "core/io/damaged_header.h"

namespace tl {

Error damagedHeader(const std::string& path, std::string detail) {
    constexpr std::size_t kMaxDetail = 160;
    if (detail.size() > kMaxDetail) detail = detail.substr(0, kMaxDetail - 3) + "...";
    for (char& c : detail)
        if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
    return Error::badInput(quoted(path) + ": the header is damaged (" + detail + ").");
}

}  // namespace tl
