#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "motionblur/render.h"
#include "motionblur/segmentation.h"
#include "support/test_support.h"

namespace tl::motionblur {

namespace {

const JsonLocation kAt{"test.json", ""};

/// 240 × 160: a red rectangle (layer 1) partly covered by a blue disc (layer 2) on a grey-green
/// textured background; 8-bit sRGB-like values, as a photo would be.
struct Overlap {
    int W = 240, H = 160;
    PixelRect red{40, 40, 160, 120};
    glm::vec2 disc{150, 80};
    float r = 25;
    bool inDisc(int x, int y) const { return std::hypot(x + 0.5f - disc.x, y + 0.5f - disc.y) < r; }
    bool inRed(int x, int y) const { return x >= red.x0 && x < red.x1 && y >= red.y0 && y < red.y1; }
    Image photo() const {
        Image img(W, H, 3, PixelType::Float);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                float n = test::noiseSample(7, x, y, 0, -0.04f, 0.04f);
                float* p = &img.at<float>(x, y, 0);
                if (inDisc(x, y)) p[0] = 0.1f + n, p[1] = 0.15f + n, p[2] = 0.8f + n;
                else if (inRed(x, y)) p[0] = 0.8f + n, p[1] = 0.12f + n, p[2] = 0.1f + n;
                else p[0] = 0.35f + n + 0.05f * std::sin(0.2f * x), p[1] = 0.45f + n, p[2] = 0.3f + n;
            }
        return img;
    }
};

MotionBlurDocument overlapDocument() {
    MotionBlurDocument d;
    d.rect = {20, 20, 200, 140};
    d.scribbles.push_back({0, {{25, 30}, {195, 30}}, 6});
    d.scribbles.push_back({0, {{25, 130}, {195, 130}}, 6});
    d.scribbles.push_back({1, {{50, 60}, {110, 100}}, 8});
    d.scribbles.push_back({1, {{60, 110}, {140, 112}}, 6});
    d.scribbles.push_back({2, {{140, 75}, {160, 85}}, 8});
    ObjectSpec red;
    red.id = "red";
    red.layer = 1;
    red.at = {60, 60};
    ObjectSpec ball;
    ball.id = "ball";
    ball.layer = 2;
    ball.at = {150, 80};
    ball.motion.type = MotionType::Vector;
    ball.motion.vector = {-30, 0};
    d.objects = {red, ball};
    return d;
}

}  // namespace

TEST(Layers, OverlappingObjectsAreSegmentedIntoTwoDepthLayers) {
    Overlap o;
    Image photo = convert(o.photo().view(), PixelType::U8);
    MotionBlurDocument d = overlapDocument();
    d.edgeGrowPx = 0;  // the segmentation itself
    SilentProgress progress;
    auto scene = buildScene(d, photo.view(), {}, kAt, progress);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    long inter1 = 0, union1 = 0, inter2 = 0, union2 = 0;
    for (int y = 0; y < o.H; ++y)
        for (int x = 0; x < o.W; ++x) {
            int l = scene->labels.at<std::uint8_t>(x, y);
            bool t1 = o.inRed(x, y) || o.inDisc(x, y), t2 = o.inDisc(x, y);
            inter1 += (l >= 1) && t1;
            union1 += (l >= 1) || t1;
            inter2 += (l == 2) && t2;
            union2 += (l == 2) || t2;
        }
    double iou1 = double(inter1) / union1, iou2 = double(inter2) / union2;
    std::printf("layer 1 IoU %.4f, layer 2 IoU %.4f\n", iou1, iou2);
    EXPECT_GT(iou1, 0.97);
    EXPECT_GT(iou2, 0.95);
    ASSERT_EQ(scene->objects.size(), 3u);
    EXPECT_EQ(scene->objects[1].id, "red");
    EXPECT_EQ(scene->objects[2].id, "ball");
    EXPECT_EQ(scene->depth[80 * o.W + 150], 2);
    EXPECT_EQ(scene->depth[60 * o.W + 60], 1);
    EXPECT_EQ(scene->depth[10 * o.W + 10], 0);
}

TEST(Layers, SwappingTheOrderSwapsWhoCoversWhom) {
    Overlap o;
    Image photo8 = convert(o.photo().view(), PixelType::U8);
    MotionBlurDocument d = overlapDocument();  // the ball moves 30 px left over the red
    SilentProgress progress;
    auto front = renderPhoto(d, photo8.view(), ColorSpace::linear(), {}, kAt, progress);
    d.order = {"ball", "red"};
    auto behind = renderPhoto(d, photo8.view(), ColorSpace::linear(), {}, kAt, progress);
    ASSERT_TRUE(front.ok() && behind.ok());
    Image photo = convert(photo8.view(), PixelType::Float);
    // Left of the ball, inside the red: the ball's smear covers it when the ball is in front;
    // when the red is in front (and static) it hides the smear and stays exactly as it was.
    int x = 118, y = 80;
    float blueIn = photo.at<float>(x, y, 2);
    EXPECT_GT(front->at<float>(x, y, 2), blueIn + 0.1f);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(behind->at<float>(x, y, c), photo.at<float>(x, y, c), 1e-6f);
    // Beyond the red's right edge the ball is not covered in either order: both smear it.
    EXPECT_LT(front->at<float>(172, 80, 2), photo.at<float>(172, 80, 2) - 0.05f);
    EXPECT_LT(behind->at<float>(172, 80, 2), photo.at<float>(172, 80, 2) - 0.05f);
}

TEST(Layers, ConnectedComponentsAreObjects) {
    Image labels(40, 20, 1, PixelType::U8);
    for (int y = 2; y < 8; ++y)
        for (int x = 2; x < 8; ++x) labels.at<std::uint8_t>(x, y) = 1;
    for (int y = 10; y < 18; ++y)
        for (int x = 20; x < 30; ++x) labels.at<std::uint8_t>(x, y) = 1;
    for (int y = 2; y < 6; ++y)
        for (int x = 30; x < 34; ++x) labels.at<std::uint8_t>(x, y) = 3;
    Components c = layerComponents(labels.view());
    ASSERT_EQ(c.list.size(), 3u);
    EXPECT_EQ(c.list[0].area, 36);
    EXPECT_EQ(c.list[1].area, 80);
    EXPECT_EQ(c.list[2].layer, 3);
    EXPECT_EQ(componentAt(c, 1, {25, 14}), 1);
    EXPECT_EQ(componentAt(c, 1, {10, 5}), 0);  // 2 px off the component: the nearest one
    EXPECT_EQ(componentAt(c, 3, {5, 5}), -1);
}

}  // namespace tl::motionblur

namespace tl::motionblur {

TEST(Layers, AScribbleReSegmentsIncrementally) {
    // Start with the layer-1 scribbles only, then add the ball's layer-2 scribble: layer 1 is
    // re-run from its session (few iterations), layer 2 appears, and the labels match a one-shot
    // segmentation of all the scribbles.
    Overlap o;
    Image photo = convert(o.photo().view(), PixelType::U8);
    MotionBlurDocument d = overlapDocument();
    LayerInput in;
    in.photo = photo.view();
    in.rect = PixelRect{20, 20, 200, 140};
    for (const LabelledScribble& s : d.scribbles)
        if (s.label != 2) in.scribbles.push_back({s.label, toPoints(s.points), s.widthPx});
    SilentProgress progress;
    auto session = LayeredSegmentation::start(in, progress);
    ASSERT_TRUE(session.ok()) << session.error().message;
    long layer2 = 0;
    for (int y = 0; y < o.H; ++y)
        for (int x = 0; x < o.W; ++x) layer2 += session->labels().at<std::uint8_t>(x, y) == 2;
    EXPECT_EQ(layer2, 0);
    const LabelledScribble& ball = d.scribbles.back();
    ASSERT_EQ(ball.label, 2);
    ASSERT_TRUE(session->addScribble({2, toPoints(ball.points), ball.widthPx}, progress).ok());
    EXPECT_LE(session->lastLayer1Iterations(), in.params.incrementalIterations);
    in.scribbles.push_back({2, toPoints(ball.points), ball.widthPx});
    auto once = segmentLayers(in, progress);
    ASSERT_TRUE(once.ok());
    long differ = 0, disc = 0;
    for (int y = 0; y < o.H; ++y)
        for (int x = 0; x < o.W; ++x) {
            differ += session->labels().at<std::uint8_t>(x, y) != once->at<std::uint8_t>(x, y);
            disc += session->labels().at<std::uint8_t>(x, y) == 2 && o.inDisc(x, y);
        }
    EXPECT_LT(differ, 20);
    EXPECT_GT(disc, 0.95 * 3.14159 * 25 * 25);
    EXPECT_FALSE(session->addScribble({1, {{1, 1}}, 4.0f}, progress).ok());
}

}  // namespace tl::motionblur
