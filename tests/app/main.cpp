// The studio tests' main: a QApplication (OpenGL 4.3 core, shared contexts), settings and
// autosaves in a scratch home, then GoogleTest. Without a display every test skips, saying so.
#include <gtest/gtest.h>

#include <QApplication>

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>

#include "app/qt_gl_context.h"
#include "app/studio.h"
#include "app_test.h"

namespace tl::test {
bool g_haveDisplay = false;
}

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    bool listing = false;
    for (int i = 1; i < argc; ++i)
        if (std::strstr(argv[i], "gtest_list_tests")) listing = true;
    tl::test::g_haveDisplay = !listing && tl::app::hasDisplay();
    if (listing || !tl::test::g_haveDisplay) return RUN_ALL_TESTS();

    // Preferences, recent files and untitled autosaves of a run stay out of the user's home.
    const auto home = std::filesystem::path(TL_BINARY_DIR) / "test-scratch" / ("app-home-" + std::to_string(::getpid()));
    std::filesystem::remove_all(home);
    std::filesystem::create_directories(home);
    setenv("XDG_CONFIG_HOME", (home / "config").c_str(), 1);
    setenv("XDG_DATA_HOME", (home / "data").c_str(), 1);
    setenv("XDG_CACHE_HOME", (home / "cache").c_str(), 1);

    tl::app::configureOpenGl();
    int status = 0;
    {
        QApplication app(argc, argv);
        tl::app::applyStudioLook();
        status = RUN_ALL_TESTS();
        tl::app::releaseDisplayContext();
    }
    std::error_code ec;
    std::filesystem::remove_all(home, ec);
    return status;
}
