// Loads libtimelight-oiio.so (core/io/oiio_api.h) on first use.
#include <dlfcn.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "core/io/oiio_api.h"
#include "core/parallel.h"

namespace tl {

namespace {

constexpr const char* kModule = "libtimelight-oiio.so";

std::atomic<const TlOiioApi*> g_api{nullptr};
std::atomic<int> g_threads{0};

/// Beside the module (or program) holding this code, in its lib/ folder, else in the build tree.
std::vector<std::filesystem::path> candidates() {
    std::vector<std::filesystem::path> out;
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&oiioLoaded), &info) != 0 && info.dli_fname) {
        std::error_code ec;
        std::filesystem::path self = std::filesystem::canonical(info.dli_fname, ec);
        if (!ec) {
            out.push_back(self.parent_path() / kModule);
            out.push_back(self.parent_path() / "lib" / kModule);
        }
    }
    out.push_back(std::filesystem::path(TL_MODULE_DIR) / kModule);
    return out;
}

}  // namespace

const TlOiioApi* oiioApi(std::string* why) {
    static std::mutex mutex;
    static std::string error;
    if (const TlOiioApi* api = g_api.load()) return api;
    std::lock_guard lock(mutex);
    if (const TlOiioApi* api = g_api.load()) return api;
    if (error.empty()) {
        for (const auto& path : candidates()) {
            std::error_code ec;
            if (!std::filesystem::exists(path, ec)) continue;
            void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
            if (!module) {
                const char* e = dlerror();
                error = e ? e : path.string();
                break;
            }
            using Entry = const TlOiioApi* (*)();
            auto entry = reinterpret_cast<Entry>(dlsym(module, "timelight_oiio_api"));
            const TlOiioApi* api = entry ? entry() : nullptr;
            if (!api || api->version != kTlOiioApiVersion) {
                error = path.string() + " is not this timelight's OpenImageIO module";
                break;
            }
            if (int n = g_threads.load(); n > 0) api->set_threads(n);
            g_api.store(api);
            return api;
        }
        if (error.empty()) error = std::string(kModule) + " was not found beside the program";
    }
    if (why) *why = error;
    return nullptr;
}

bool oiioLoaded() { return g_api.load() != nullptr; }

void setOiioThreads(int n) {
    g_threads.store(n);
    if (const TlOiioApi* api = g_api.load()) api->set_threads(n);
}

}  // namespace tl
