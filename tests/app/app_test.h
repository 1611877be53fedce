#pragma once
// Shared pieces of the studio tests: the display check, media the tests write, and reading the
// viewport back.
#include <gtest/gtest.h>

#include <QImage>

#include "core/image/image.h"

namespace tl::test {

extern bool g_haveDisplay;

#define SKIP_WITHOUT_DISPLAY()                                                                          \
    do {                                                                                                \
        if (!::tl::test::g_haveDisplay)                                                                 \
            GTEST_SKIP() << "no display (DISPLAY is not set): the studio tests run under xvfb-run, "    \
                            "as scripts/test.sh does";                                                  \
    } while (0)

}  // namespace tl::test
