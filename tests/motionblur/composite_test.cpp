#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/io/image_io.h"
#include "motionblur/composite.h"
#include "motionblur/effects.h"
#include "motionblur/render.h"
#include "motionblur/scene.h"
#include "support/test_support.h"

namespace tl::motionblur {

namespace {

const JsonLocation kAt{"test.json", ""};

/// A document with one imported layer-1 mask and one object on it.
MotionBlurDocument oneObjectDocument(glm::vec2 motion, Anchor anchor) {
    MotionBlurDocument d;
    d.photo.path = "photo.exr";
    d.masks.push_back({1, MediaRef{"mask.png", {}}});
    ObjectSpec o;
    o.id = "disc";
    o.layer = 1;
    o.motion.type = MotionType::Vector;
    o.motion.vector = {motion.x, motion.y};
    o.motion.anchor = anchor;
    d.objects.push_back(o);
    return d;
}

Image render(const MotionBlurDocument& d, const Image& photo, const Image& mask) {
    SilentProgress progress;
    std::array<Image, 4> masks;
    masks[0] = mask.clone();
    auto out = renderPhoto(d, photo.view(), ColorSpace::linear(), std::move(masks), kAt, progress);
    EXPECT_TRUE(out.ok()) << (out.ok() ? "" : out.error().message);
    return out.ok() ? std::move(*out) : Image();
}

void savePng(const Image& linear, const std::string& name) {
    Image e = linear.clone();
    encodeInPlace(e.view(), ColorSpace::srgb());
    (void)writeImage(std::string(TL_BINARY_DIR) + "/" + name, convert(e.view(), PixelType::U8));
}

/// Pixels within `pad` of the disc's swept path start → start + motion.
Image sweptRegion(const test::DiscScene& s, float pad) {
    Image r(s.width, s.height, 1, PixelType::Float);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
            r.at<float>(x, y) =
                distanceToSegment({x + 0.5f, y + 0.5f}, s.centre, s.centre + s.motion) <= s.radius + pad ? 1.0f : 0.0f;
    return r;
}

}  // namespace

TEST(MotionBlurComposite, BeatsWholeImageBlurAndNaivePasteOnGroundTruth) {
    test::DiscScene s;  // 240 × 160, disc r = 30 moving 40 px right
    Image truth = test::renderGroundTruth(s, 64);
    Image input = test::renderSubframe(s, 0.0f);
    Image mask = test::discMask(s);

    Image ours = render(oneObjectDocument(s.motion, Anchor::Start), input, mask);
    ASSERT_FALSE(ours.empty());

    glm::vec2 rel[] = {{0, 0}, s.motion};
    Kernel k = psfFromPath(anchorTrajectory(rel, Anchor::Start));
    Image whole(s.width, s.height, 3, PixelType::Float);
    convolve(input.view(), k, whole.view());
    // Naive: blur the masked object and paste it over the photo with its blurred mask.
    Image premult(s.width, s.height, 4, PixelType::Float), q(s.width, s.height, 4, PixelType::Float);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            float m = mask.at<float>(x, y);
            for (int c = 0; c < 3; ++c) premult.at<float>(x, y, c) = m * input.at<float>(x, y, c);
            premult.at<float>(x, y, 3) = m;
        }
    convolve(premult.view(), k, q.view());
    Image naive(s.width, s.height, 3, PixelType::Float);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
            for (int c = 0; c < 3; ++c)
                naive.at<float>(x, y, c) = q.at<float>(x, y, c) + (1 - q.at<float>(x, y, 3)) * input.at<float>(x, y, c);

    Image region = sweptRegion(s, 2.0f);
    double pOurs = test::regionPsnr(ours, truth, region), pWhole = test::regionPsnr(whole, truth, region),
           pNaive = test::regionPsnr(naive, truth, region);
    double sOurs = test::regionSsim(ours, truth, region), sWhole = test::regionSsim(whole, truth, region),
           sNaive = test::regionSsim(naive, truth, region);
    std::printf("blur region: timelight PSNR %.2f dB SSIM %.4f | whole-image blur PSNR %.2f dB SSIM %.4f | "
                "naive paste PSNR %.2f dB SSIM %.4f\n",
                pOurs, sOurs, pWhole, sWhole, pNaive, sNaive);
    savePng(truth, "motionblur_truth.png");
    savePng(ours, "motionblur_ours.png");
    {
        Image diff(s.width, s.height, 3, PixelType::Float);
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width * 3; ++x) diff.row<float>(y)[x] = 4.0f * std::abs(ours.row<float>(y)[x] - truth.row<float>(y)[x]);
        savePng(diff, "motionblur_diff.png");
    }
    EXPECT_GE(pOurs, pWhole + 3.0);
    EXPECT_GE(pOurs, pNaive + 3.0);
    EXPECT_GT(pOurs, 25.0);
    EXPECT_GT(sOurs, sWhole);
    EXPECT_GT(sOurs, sNaive);
}

TEST(MotionBlurComposite, ThePatchFillContinuesABrickWallWhereTheMirrorBreaksIt) {
    test::DiscScene s;  // the disc moving 40 px right over bricks
    s.bricks = true;
    const Image truth = test::renderGroundTruth(s, 64), input = test::renderSubframe(s, 0.0f), mask = test::discMask(s);
    MotionBlurDocument d = oneObjectDocument(s.motion, Anchor::Start);
    const Image patch = render(d, input, mask);
    d.revealedFill = RevealedFill::Mirror;
    const Image mirror = render(d, input, mask);
    ASSERT_FALSE(patch.empty());
    ASSERT_FALSE(mirror.empty());
    const Image swept = sweptRegion(s, 2.0f), start = sweptRegion(test::DiscScene{.radius = s.radius - 1, .motion = {0, 0}}, 0.0f);
    const double pPatch = test::regionPsnr(patch, truth, swept), pMirror = test::regionPsnr(mirror, truth, swept);
    const double fPatch = test::regionPsnr(patch, truth, start), fMirror = test::regionPsnr(mirror, truth, start);
    const Image whole(s.width, s.height, 1, PixelType::Float);
    Image all = whole.clone();
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) all.at<float>(x, y) = 1.0f;
    std::printf("bricks: swept region patch %.2f dB, mirror %.2f dB | start footprint patch %.2f, mirror %.2f | whole "
                "frame patch %.2f, mirror %.2f\n",
                pPatch, pMirror, fPatch, fMirror, test::regionPsnr(patch, truth, all), test::regionPsnr(mirror, truth, all));
    savePng(patch, "motionblur_bricks_patch.png");
    savePng(mirror, "motionblur_bricks_mirror.png");
    savePng(truth, "motionblur_bricks_truth.png");
    EXPECT_GE(pPatch, pMirror + 3.0);
    EXPECT_GE(fPatch, fMirror + 3.0);
    EXPECT_GE(pPatch, 31.0);
}

TEST(MotionBlurComposite, APanningCameraStreaksTheBrickWallBehindTheSharpObject) {
    // The camera follows the disc: the wall streaks by 40 px behind it, and what passes behind
    // the disc during the exposure is wall the photo never shows.
    test::DiscScene s;
    s.bricks = true;
    s.objectMoves = false;
    const Image truth = test::renderGroundTruth(s, 64), input = test::renderSubframe(s, 0.0f), mask = test::discMask(s);
    MotionBlurDocument d = oneObjectDocument(s.motion, Anchor::Start);
    d.camera = CameraMode::Panning;
    const Image patch = render(d, input, mask);
    d.revealedFill = RevealedFill::Mirror;
    const Image mirror = render(d, input, mask);
    ASSERT_FALSE(patch.empty());
    ASSERT_FALSE(mirror.empty());
    // The band the wall passes behind the disc in: the disc's rows, up to the motion's length
    // beside it, the disc itself left out.
    Image band(s.width, s.height, 1, PixelType::Float);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const float dx = x + 0.5f - s.centre.x, dy = y + 0.5f - s.centre.y;
            const bool rows = std::abs(dy) < s.radius - 2, near = std::abs(dx) < s.radius + s.motion.x;
            band.at<float>(x, y) = rows && near && std::hypot(dx, dy) > s.radius + 1 ? 1.0f : 0.0f;
        }
    const double pPatch = test::regionPsnr(patch, truth, band), pMirror = test::regionPsnr(mirror, truth, band);
    std::printf("panning over bricks, the band behind the disc: patch %.2f dB, mirror %.2f dB\n", pPatch, pMirror);
    savePng(patch, "motionblur_panning_bricks_patch.png");
    savePng(truth, "motionblur_panning_bricks_truth.png");
    EXPECT_GE(pPatch, pMirror + 1.0);
}

TEST(MotionBlurComposite, WithoutInpaintingTheDisocclusionDarkens) {
    // The text's ablation: disoccluded pixels taken as black leave a dark halo; the mirror
    // inpainting removes it.
    test::DiscScene s;
    Image truth = test::renderGroundTruth(s, 64);
    Image input = test::renderSubframe(s, 0.0f);
    Image mask = test::discMask(s);
    MotionBlurDocument d = oneObjectDocument(s.motion, Anchor::Start);
    SilentProgress progress;
    std::array<Image, 4> masks;
    masks[0] = mask.clone();
    auto scene = buildScene(d, input.view(), std::move(masks), kAt, progress);
    ASSERT_TRUE(scene.ok());
    auto objects = buildLayerObjects(d, *scene, kAt, progress);
    ASSERT_TRUE(objects.ok());
    CompositeInput ci;
    ci.photo = input.view();
    ci.depth = &scene->depth;
    ci.objects = std::move(*objects);
    ci.inpaint = false;
    auto without = compositeLayers(ci, progress);
    ci.inpaint = true;
    auto with = compositeLayers(ci, progress);
    ASSERT_TRUE(without.ok() && with.ok());
    Image region = sweptRegion(s, 2.0f);
    double pWith = test::regionPsnr(*with, truth, region), pWithout = test::regionPsnr(*without, truth, region);
    std::printf("inpainting: with %.2f dB, without %.2f dB\n", pWith, pWithout);
    EXPECT_GE(pWith, pWithout + 3.0);
}

TEST(MotionBlurComposite, MovingBackgroundLeavesTheStaticObjectSharpWithoutHalo) {
    // A panning camera follows the disc: the disc stays sharp, the background streaks.
    test::DiscScene s;
    s.objectMoves = false;
    s.motion = {30.0f, 0.0f};
    Image input = test::renderSubframe(s, 0.0f);
    Image mask = test::discMask(s);
    MotionBlurDocument d = oneObjectDocument(s.motion, Anchor::Middle);
    d.camera = CameraMode::Panning;
    Image out = render(d, input, mask);
    ASSERT_FALSE(out.empty());
    savePng(out, "motionblur_panning.png");

    // The background alone, blurred with the background's kernel: what the streaks should be.
    Image bg(s.width, s.height, 3, PixelType::Float), bgBlur(s.width, s.height, 3, PixelType::Float);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) test::backgroundColour(x + 0.5f, y + 0.5f, &bg.at<float>(x, y, 0));
    glm::vec2 rel[] = {{0, 0}, -s.motion};
    convolve(bg.view(), psfFromPath(anchorTrajectory(rel, Anchor::Middle)), bgBlur.view());

    double worstInside = 0, ringR = 0, ringTruthR = 0, ringL = 0, ringTruthL = 0, worstFar = 0;
    int ring = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            float dist = std::hypot(x + 0.5f - s.centre.x, y + 0.5f - s.centre.y) - s.radius;
            if (dist < -2.0f)
                for (int c = 0; c < 3; ++c)
                    worstInside = std::max(worstInside, double(std::abs(out.at<float>(x, y, c) - input.at<float>(x, y, c))));
            if (dist > 1.0f && dist < 16.0f) {
                auto luma = [](const Image& im, int x, int y) {
                    return 0.2126 * im.at<float>(x, y, 0) + 0.7152 * im.at<float>(x, y, 1) + 0.0722 * im.at<float>(x, y, 2);
                };
                ringL += luma(out, x, y);
                ringTruthL += luma(bgBlur, x, y);
                ringR += out.at<float>(x, y, 0);
                ringTruthR += bgBlur.at<float>(x, y, 0);
                ++ring;
            }
            if (dist > 20.0f && x > 20 && x < s.width - 20)
                for (int c = 0; c < 3; ++c)
                    worstFar = std::max(worstFar, double(std::abs(out.at<float>(x, y, c) - bgBlur.at<float>(x, y, c))));
        }
    std::printf("panning: object max change %.2g, ring luma %.4f vs %.4f, ring red %.4f vs %.4f\n", worstInside,
                ringL / ring, ringTruthL / ring, ringR / ring, ringTruthR / ring);
    EXPECT_LT(worstInside, 1e-6);                         // object pixels away from its edge unchanged
    EXPECT_LT(worstFar, 1e-5);                            // the background is blurred
    EXPECT_GT(ringL / ring, 0.97 * ringTruthL / ring);    // no dark halo around the object
    EXPECT_LT(ringR / ring, ringTruthR / ring + 0.01);    // no red leaking out of the object
}

TEST(MirrorInpaint, MirrorsAcrossTheBoundaryAndPingPongsInShortRuns) {
    // One row: background (object 0) with value x at column x, a moving nearer object 1 on
    // columns 5–14 and static nearer objects 2 on columns 0–1 and 15–19.
    const int W = 20, H = 3;
    Image photo(W, H, 3, PixelType::Float);
    std::vector<std::uint16_t> depth(W * H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            for (int c = 0; c < 3; ++c) photo.at<float>(x, y, c) = float(x);
            depth[y * W + x] = (x <= 1 || x >= 15) ? 2 : (x >= 5 ? 1 : 0);
        }
    CompositeInput ci;
    ci.photo = photo.view();
    ci.depth = &depth;
    ci.objects.resize(3);
    glm::vec2 rel[] = {{0, 0}, {12, 0}};
    Kernel k = psfFromPath(anchorTrajectory(rel, Anchor::Middle));
    ci.objects[1].kernels = {k, k, k};
    ci.objects[1].direction = {1, 0};
    Image premult(W, H, 4, PixelType::Float);
    EXPECT_GT(mirrorInpaint(ci, 0, premult.view()), 0);
    auto filled = [&](int x) { return premult.at<float>(x, 1, 3) == 1.0f ? premult.at<float>(x, 1, 0) : -1.0f; };
    // Background run is columns 2–4 (3 px). Column 5 is 1 step inside: mirrors to 4; 6 → 3; 7 → 2;
    // 8 needs a 4th pixel: the run is cut by object 2, so it reflects back: 2; 9 → 3; 10 → 4; 11 → 4.
    EXPECT_EQ(filled(5), 4.0f);
    EXPECT_EQ(filled(6), 3.0f);
    EXPECT_EQ(filled(7), 2.0f);
    EXPECT_EQ(filled(8), 2.0f);
    EXPECT_EQ(filled(9), 3.0f);
    EXPECT_EQ(filled(10), 4.0f);
    EXPECT_EQ(filled(11), 4.0f);
    // Object 2 is static and the background too: nothing is revealed there, nothing filled.
    EXPECT_EQ(filled(19), -1.0f);
}

TEST(MotionTrail, KeepsTheObjectSharpOverItsBlur) {
    test::DiscScene s;
    Image input = test::renderSubframe(s, 0.0f);
    Image mask = test::discMask(s);
    MotionBlurDocument d = oneObjectDocument({40.0f, 0.0f}, Anchor::End);
    d.objects[0].trail = true;
    Image out = render(d, input, mask);
    ASSERT_FALSE(out.empty());
    savePng(out, "motionblur_trail.png");
    double worstInside = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
            if (mask.at<float>(x, y) > 0.5f)
                for (int c = 0; c < 3; ++c)
                    worstInside = std::max(worstInside, double(std::abs(out.at<float>(x, y, c) - input.at<float>(x, y, c))));
    EXPECT_LT(worstInside, 1e-6);
    // The object moved 40 px right and the photo shows where it ended: the trail lies behind it,
    // on the left, and carries its red; the side ahead is untouched.
    int y = int(s.centre.y);
    float behind = out.at<float>(int(s.centre.x - s.radius - 15), y, 0);
    float ahead = out.at<float>(int(s.centre.x + s.radius + 15), y, 0);
    float bgBehind = input.at<float>(int(s.centre.x - s.radius - 15), y, 0);
    float bgAhead = input.at<float>(int(s.centre.x + s.radius + 15), y, 0);
    EXPECT_GT(behind - bgBehind, 0.1f);
    EXPECT_NEAR(ahead, bgAhead, 1e-5f);
}

TEST(HarrisShutter, RedAndBlueFollowHalfTheMotionEachWay) {
    // A white square on black, motion 24 px right (middle anchor): green stays put, red's mass
    // moves v/4 back, blue's v/4 ahead.
    const int W = 96, H = 48;
    Image photo(W, H, 3, PixelType::Float), mask(W, H, 1, PixelType::Float);
    for (int y = 20; y < 28; ++y)
        for (int x = 44; x < 52; ++x) {
            for (int c = 0; c < 3; ++c) photo.at<float>(x, y, c) = 1.0f;
            mask.at<float>(x, y) = 1.0f;
        }
    MotionBlurDocument d = oneObjectDocument({24.0f, 0.0f}, Anchor::Middle);
    d.objects[0].harris = true;
    Image out = render(d, photo, mask);
    ASSERT_FALSE(out.empty());
    double cx[3] = {0, 0, 0}, m[3] = {0, 0, 0};
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            for (int c = 0; c < 3; ++c) {
                cx[c] += out.at<float>(x, y, c) * (x + 0.5);
                m[c] += out.at<float>(x, y, c);
            }
    for (int c = 0; c < 3; ++c) cx[c] /= m[c];
    EXPECT_NEAR(cx[1], 48.0, 1e-3);
    EXPECT_NEAR(cx[0], 48.0 - 6.0, 0.05);
    EXPECT_NEAR(cx[2], 48.0 + 6.0, 0.05);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c], 64.0, 1e-2) << c;  // energy kept
    // Green is the object where the photo shows it.
    EXPECT_NEAR(out.at<float>(47, 23, 1), 1.0f, 1e-6f);
    EXPECT_NEAR(out.at<float>(40, 23, 1), 0.0f, 1e-6f);
    // Red reaches back to −v/2, not ahead of the square; blue the other way.
    EXPECT_GT(out.at<float>(34, 23, 0), 0.0f);
    EXPECT_EQ(out.at<float>(56, 23, 0), 0.0f);
    EXPECT_GT(out.at<float>(61, 23, 2), 0.0f);
    EXPECT_EQ(out.at<float>(39, 23, 2), 0.0f);
}

TEST(Reflection, TheMirrorAxisReflectsTheMotion) {
    MotionBlurDocument d = oneObjectDocument({20.0f, -10.0f}, Anchor::Middle);
    ObjectSpec r;
    r.id = "reflection";
    r.layer = 1;
    r.mirrorOf = "disc";
    d.objects.push_back(r);
    d.mirror = MirrorAxis{{0.0f, 100.0f}, {50.0f, 100.0f}};  // a horizontal water line
    auto traj = effectiveTrajectory(d, 1);
    ASSERT_TRUE(traj.has_value());
    glm::vec2 net = traj->back() - traj->front();
    EXPECT_NEAR(net.x, 20.0f, 1e-5f);
    EXPECT_NEAR(net.y, 10.0f, 1e-5f);
    EXPECT_NEAR(reflectPoint({10, 90}, Axis{{0, 100}, {50, 100}}).y, 110.0f, 1e-5f);
    EXPECT_NEAR(reflectVector({1, 0}, Axis{{0, 0}, {1, 1}}).y, 1.0f, 1e-6f);
}

}  // namespace tl::motionblur

namespace tl::motionblur {

TEST(Reflection, AReflectedObjectBlursAsTheMirrorImage) {
    // A disc above a water line and its reflection below, on a vertically symmetric photo: with
    // the reflection's motion mirrored from the disc's, the render is symmetric too.
    const int W = 160, H = 120;
    Image photo(W, H, 3, PixelType::Float), mask(W, H, 1, PixelType::Float);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            float my = y < H / 2 ? y : H - 1 - y;  // symmetric about y = 59.5
            float* p = &photo.at<float>(x, y, 0);
            p[0] = 0.3f + 0.2f * std::sin(0.3f * x + 0.1f * my);
            p[1] = 0.5f;
            p[2] = 0.4f + 0.1f * std::cos(0.2f * my);
            if (std::hypot(x + 0.5f - 70.0f, my + 0.5f - 30.0f) < 15.0f) {
                p[0] = 0.9f;
                p[1] = 0.2f + 0.01f * x;
                p[2] = 0.1f;
                mask.at<float>(x, y) = 1.0f;
            }
        }
    MotionBlurDocument d = oneObjectDocument({20.0f, -10.0f}, Anchor::Middle);
    d.objects[0].at = {70, 30};
    ObjectSpec r;
    r.id = "reflection";
    r.layer = 1;
    r.at = {70, 89};
    r.mirrorOf = "disc";
    r.motion.type = MotionType::Vector;  // ignored: the mirror gives the motion
    r.motion.vector = {-50, 0};
    d.objects.push_back(r);
    d.mirror = MirrorAxis{{0.0f, 60.0f}, {10.0f, 60.0f}};
    auto asymmetry = [&](const Image& out) {
        double sum = 0;
        for (int y = 0; y < H / 2; ++y)
            for (int x = 0; x < W; ++x)
                for (int c = 0; c < 3; ++c) sum += std::abs(out.at<float>(x, y, c) - out.at<float>(x, H - 1 - y, c));
        return sum / (W * H / 2 * 3);
    };
    Image mirrored = render(d, photo, mask);
    // The same motion copied without the mirror: the reflection would streak the wrong way.
    d.objects[1].mirrorOf.clear();
    d.objects[1].motion.vector = {20.0f, -10.0f};
    Image copied = render(d, photo, mask);
    ASSERT_FALSE(mirrored.empty() || copied.empty());
    double a = asymmetry(mirrored), b = asymmetry(copied);
    std::printf("reflection asymmetry: mirrored %.5f, copied %.5f\n", a, b);
    // Only the inpainting's pixel walk (floor of the mirrored positions) breaks the symmetry.
    EXPECT_LT(a, 0.002);
    EXPECT_LT(a, 0.2 * b);
    EXPECT_GT(std::abs(mirrored.at<float>(88, 30, 0) - photo.at<float>(88, 30, 0)), 0.05f);  // it did blur
}

}  // namespace tl::motionblur
