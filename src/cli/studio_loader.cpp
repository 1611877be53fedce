#include "cli/studio_loader.h"

#include <dlfcn.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/display.h"

namespace tl::cli {

namespace {

constexpr const char* kStudioModule = "libtimelight-studio.so";

/// The folder of the module (or executable) this code was linked into: the studio module lies
/// beside the engine module.
std::filesystem::path ownFolder() {
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&loadableStudio), &info) == 0 || !info.dli_fname) return {};
    std::error_code ec;
    auto path = std::filesystem::canonical(info.dli_fname, ec);
    return ec ? std::filesystem::path(info.dli_fname).parent_path() : path.parent_path();
}

int openStudioModule(const Args& files) {
    const std::string path = (ownFolder() / kStudioModule).string();
    void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!module) {
        const char* why = dlerror();
        std::fprintf(stderr, "timelight: could not load the studio (%s).\n", why ? why : path.c_str());
        return 3;
    }
    using Run = int (*)(int, const char* const*);
    auto run = reinterpret_cast<Run>(dlsym(module, "timelight_studio_run"));
    if (!run) {
        std::fprintf(stderr, "timelight: %s has no studio entry (timelight_studio_run).\n", path.c_str());
        return 3;
    }
    std::vector<const char*> argv;
    for (const std::string& f : files) argv.push_back(f.c_str());
    // The module stays loaded until exit: Qt's and the drivers' destructors run from atexit.
    return run(static_cast<int>(argv.size()), argv.data());
}

}  // namespace

const StudioEntry& loadableStudio() {
    static const StudioEntry entry{
        [] { return hasDisplay(); },
        [] { return noDisplayReason(); },
        [](const Args& files) { return openStudioModule(files); },
    };
    return entry;
}

}  // namespace tl::cli

extern "C" __attribute__((visibility("default"))) int timelight_cli_main(int argc, char** argv) {
    return tl::cli::run(argc, argv, &tl::cli::loadableStudio());
}
