#include "core/install_layout.h"

#include <dlfcn.h>

#include <filesystem>

namespace tl {

namespace fs = std::filesystem;

std::string installedDataDir(const std::string& name) {
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&installedDataDir), &info) == 0 || !info.dli_fname) return {};
    std::error_code ec;
    const fs::path self = fs::canonical(info.dli_fname, ec);
    if (ec) return {};
    const fs::path folder = self.parent_path();  // PREFIX/lib/timelight when installed
    if (folder.filename() != "timelight" || folder.parent_path().filename() != "lib") return {};
    const fs::path data = folder.parent_path().parent_path() / "share" / "timelight" / name;
    return fs::is_directory(data, ec) ? data.string() : std::string();
}

}  // namespace tl
