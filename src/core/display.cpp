#include "core/display.h"

#include <cstdlib>
#include <string>

namespace tl {

namespace {
bool envSet(const char* name) {
    const char* v = std::getenv(name);
    return v && *v;
}
}  // namespace

bool hasDisplay() {
    if (envSet("QT_QPA_PLATFORM")) {
        std::string p = std::getenv("QT_QPA_PLATFORM");
        if (p.rfind("offscreen", 0) == 0 || p.rfind("vnc", 0) == 0 || p.rfind("minimal", 0) == 0) return true;
    }
    return envSet("DISPLAY") || envSet("WAYLAND_DISPLAY");
}

std::string noDisplayReason() { return "no display to open the studio on (DISPLAY is not set)"; }

}  // namespace tl
