// The studio's OpenGL context as the third gpu::Context provider: it runs a compute pass, and the
// viewport draws the pass's output texture as it is, without a read-back.
#include <gtest/gtest.h>

#include <QPainter>
#include <QTest>

#include <cmath>

#include "app/qt_gl_context.h"
#include "app/viewport.h"
#include "app_test.h"
#include "core/color/transfer.h"
#include "gpu/weighted_sum.h"
#include "support/test_support.h"

namespace tl {

using app::Viewport;

TEST(QtGlContext, IsAnOpenGl43ProviderNamedQt) {
    SKIP_WITHOUT_DISPLAY();
    std::string why;
    app::QtGlContext* c = app::displayContext(&why);
    ASSERT_NE(c, nullptr) << why;
    EXPECT_EQ(c->name(), "Qt");
    EXPECT_TRUE(c->version().atLeast(4, 3)) << c->describe();
    ASSERT_TRUE(c->makeCurrent());
    EXPECT_EQ(gpu::Context::current(), c);
    c->doneCurrent();
    EXPECT_EQ(gpu::Context::current(), nullptr);
}

TEST(QtGlContext, AComputePassOutputIsShownWithoutAReadBack) {
    SKIP_WITHOUT_DISPLAY();
    constexpr int w = 96, h = 64;
    Image a = test::noiseImage(1, w, h, 3, PixelType::Float, 0.0f, 1.0f);
    Image b = test::noiseImage(2, w, h, 3, PixelType::Float, 0.0f, 1.0f);
    const float weights[] = {0.25f, 0.75f};
    const int layers[] = {0, 1};
    std::shared_ptr<gpu::Texture> out;
    bool ran = app::withDisplayContext([&](app::QtGlContext& ctx) {
        auto stack = gpu::FrameStack::create(w, h, 2, PixelType::Float);
        ASSERT_TRUE(stack.ok()) << stack.error().message;
        ASSERT_TRUE(stack->upload(0, a.view()).ok());
        ASSERT_TRUE(stack->upload(1, b.view()).ok());
        auto pass = gpu::WeightedSumPass::create();
        ASSERT_TRUE(pass.ok()) << pass.error().message;
        auto tex = gpu::Texture::create2D(w, h, gpu::TextureFormat::RGBA32F);
        ASSERT_TRUE(tex.ok());
        ASSERT_TRUE(pass->run(*stack, layers, weights, *tex).ok());
        const auto errors = ctx.debugLog().takeErrors();
        EXPECT_TRUE(errors.empty()) << errors.front();
        out = std::shared_ptr<gpu::Texture>(new gpu::Texture(std::move(*tex)), [](gpu::Texture* t) {
            if (!app::withDisplayContext([&](app::QtGlContext&) { delete t; })) delete t;
        });
    });
    ASSERT_TRUE(ran);
    ASSERT_TRUE(out);

    Viewport view;
    view.resize(300, 200);
    view.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&view));
    view.setTexture(Viewport::A, out, 3);
    view.zoomOneToOne();
    QImage shot = view.grabFramebuffer().convertToFormat(QImage::Format_RGB888);
    const QPointF o = view.imageToWidget().map(QPointF(0, 0));
    int worst = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const QRgb px = shot.pixel(int(o.x()) + x, int(o.y()) + y);
            const int got[3] = {qRed(px), qGreen(px), qBlue(px)};
            for (int c = 0; c < 3; ++c) {
                const float sum = 0.25f * a.at<float>(x, y, c) + 0.75f * b.at<float>(x, y, c);
                const int want = int(std::lround(std::clamp(linearToSrgb(sum), 0.0f, 1.0f) * 255));
                worst = std::max(worst, std::abs(got[c] - want));
            }
        }
    EXPECT_LE(worst, 1) << "the pass's texture, drawn by the viewport, is the weighted sum";
}

}  // namespace tl

namespace tl {

TEST(Viewport, OverlayHooksDrawInImageCoordinates) {
    SKIP_WITHOUT_DISPLAY();
    Viewport view;
    view.resize(300, 200);
    view.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&view));
    auto img = std::make_shared<Image>(80, 60, 3, PixelType::Float);
    view.setImage(Viewport::A, img);
    view.zoomOneToOne();
    int calls = 0;
    const int id = view.addOverlay([&](QPainter& p, const QTransform& t) {
        ++calls;
        p.fillRect(t.mapRect(QRectF(10, 10, 10, 10)), QColor(255, 0, 0));
    });
    QImage shot = view.grab().toImage();
    EXPECT_GT(calls, 0);
    const QPointF inside = view.imageToWidget().map(QPointF(15, 15));
    const QPointF outside = view.imageToWidget().map(QPointF(40, 40));
    EXPECT_EQ(QColor(shot.pixel(inside.toPoint())), QColor(255, 0, 0));
    EXPECT_EQ(QColor(shot.pixel(outside.toPoint())), QColor(0, 0, 0));  // the image: linear 0 is black
    view.removeOverlay(id);
    shot = view.grab().toImage();
    EXPECT_EQ(QColor(shot.pixel(inside.toPoint())), QColor(0, 0, 0));
}

}  // namespace tl
