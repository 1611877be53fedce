#pragma once
// Running the real executable from the command-line tests: exit status and stderr, and a small
// clip to render.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include "core/image/image.h"
#include "core/io/image_io.h"
#include "support/test_support.h"

namespace tl {

namespace {

struct CliRun {
    int status = -1;
    std::string err;
};

/// CliRun timelight with arguments (shell-quoted by the caller), capturing stderr; headless: as
/// if no display existed (the suite may run under Xvfb).
inline CliRun timelight(const std::string& args, bool headless = false, const std::string& env = "") {
    std::string cmd;
    if (headless) cmd = "env -u DISPLAY -u WAYLAND_DISPLAY QT_QPA_PLATFORM= ";
    if (!env.empty()) cmd += "env " + env + " ";
    cmd += TL_EXE;
    cmd += " " + args + " 2>&1 >/dev/null";
    CliRun r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf;
    while (std::fgets(buf.data(), buf.size(), p)) r.err += buf.data();
    int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

inline std::string q(const std::string& s) { return "'" + s + "'"; }

/// A 24-frame 96x54 PNG clip (sRGB, 16-bit) whose pixels vary with frame and position.
inline void writeClip(const test::ScratchDir& dir) {
    for (int f = 0; f < 24; ++f) {
        Image img(96, 54, 3, PixelType::U16);
        for (int y = 0; y < 54; ++y)
            for (int x = 0; x < 96; ++x)
                for (int c = 0; c < 3; ++c)
                    img.at<std::uint16_t>(x, y, c) = static_cast<std::uint16_t>((x * 613 + y * 877 + f * 2029 + c * 5003) % 65536);
        char name[32];
        std::snprintf(name, sizeof name, "in_%03d.png", f);
        ASSERT_TRUE(writeImage(dir.file(name), img).ok());
    }
}

}  // namespace

}  // namespace tl
