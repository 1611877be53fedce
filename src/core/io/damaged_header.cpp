#include "core/io/damaged_header.h"

#include <algorithm>

namespace tl {

Error claimsMoreThanTheFile(const std::string& path, const std::string& kind, std::string name, std::int64_t claimed,
                            std::int64_t remaining) {
    name.resize(std::min<std::size_t>(name.size(), 40));
    for (char& c : name)
        if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
    return Error::badInput(quoted(path) + ": the header is damaged (its " + kind + " \"" + name + "\" claims " +
                           std::to_string(claimed) + " bytes; the file has " + std::to_string(remaining) + " more).");
}

}  // namespace tl
