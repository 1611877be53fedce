// The studio's proxy of a motion blur render (RenderOptions::scale): the full-size labels, the
// photo and the motions at half size. It must look like the full render shrunk.
#include <gtest/gtest.h>

#include "core/document/mode_registry.h"
#include "core/io/image_io.h"
#include "motionblur/render.h"
#include "support/test_support.h"

namespace tl::motionblur {

namespace {

Expected<Image> renderAt(const std::string& project, const std::string& out, double scale) {
    auto doc = loadDocument(project);
    if (!doc) return doc.error();
    RenderOptions o;
    o.gpu = "none";
    o.quiet = true;
    o.scale = scale;
    SilentProgress progress;
    if (Status s = renderMotionBlur(RenderJob{*doc, out, o}, progress); !s) return s.error();
    return readImage(out);
}

}  // namespace

TEST(MotionBlurProxy, AHalfSizeProxyIsTheFullRenderShrunk) {
    tl::test::ScratchDir dir;
    SilentProgress progress;
    auto demos = makeMotionBlurDemo(dir.path(), progress);
    ASSERT_TRUE(demos.ok()) << demos.error().message;
    for (const DemoProject& demo : *demos) {
        SCOPED_TRACE(demo.project);
        auto full = renderAt(demo.project, dir.file("full.png"), 1.0);
        ASSERT_TRUE(full.ok()) << full.error().message;
        auto proxy = renderAt(demo.project, dir.file("proxy.png"), 0.5);
        ASSERT_TRUE(proxy.ok()) << proxy.error().message;
        ASSERT_EQ(proxy->width(), (full->width() + 1) / 2);
        ASSERT_EQ(proxy->height(), (full->height() + 1) / 2);
        const Image shrunk = resized(full->view(), proxy->width(), proxy->height(), Resample::Area);
        const double db = tl::test::psnr(proxy->view(), shrunk.view());
        // Measured 39.6 and 53.6 dB (44.4 on the objects scene with the mirror fill: the patch fill
        // picks its patches anew at each size); with the motions left unscaled (twice the blur),
        // 29.6 and 35.1.
        EXPECT_GT(db, 37.0);
        std::printf("%s: proxy vs shrunk full render %.1f dB\n", demo.output.c_str(), db);
        // The proxy is not the render: the full size still renders the same afterwards.
        auto again = renderAt(demo.project, dir.file("again.png"), 1.0);
        ASSERT_TRUE(again.ok());
        EXPECT_TRUE(identical(again->view(), full->view()));
    }
}

}  // namespace tl::motionblur
