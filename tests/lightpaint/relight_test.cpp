// Relighting weights (dissertation 2.3.2): Delaunay, Shepard, the outside-hull fallback, the
// lookup images, person-aware per-column weights and 3D sculpting.
#include <gtest/gtest.h>

#include <random>

#include <glm/geometric.hpp>

#include "lightpaint/relight/relighter.h"
#include "lightpaint/relight/sculpt.h"
#include "lightpaint/relight/weights.h"
#include "support/test_support.h"

namespace tl::lightpaint {

namespace {

std::vector<glm::vec2> randomPoints(int n, int w, int h, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> ux(0.1f * w, 0.9f * w), uy(0.1f * h, 0.9f * h);
    std::vector<glm::vec2> p;
    for (int i = 0; i < n; ++i) p.push_back({ux(rng), uy(rng)});
    return p;
}

void expectPartitionOfUnity(const Weights& ws) {
    float s = 0;
    for (const Weight& w : ws) {
        EXPECT_GE(w.w, 0.0f);
        s += w.w;
    }
    EXPECT_NEAR(s, 1.0f, 1e-5f);
}

}  // namespace

TEST(DelaunayWeights, AreNonNegativeSumToOneAndReproduceThePosition) {
    auto pts = randomPoints(60, 200, 120, 1);
    auto ip = Interpolator2D::build(pts, 200, 120);
    ASSERT_TRUE(ip.usesDelaunay());
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> ux(0.0f, 200.0f), uy(0.0f, 120.0f);
    Weights ws;
    int inside = 0;
    for (int k = 0; k < 2000; ++k) {
        const glm::vec2 p{ux(rng), uy(rng)};
        ip.weightsAt(p, ws);
        expectPartitionOfUnity(ws);
        EXPECT_LE(ws.size(), 3u);
        glm::vec2 q{0.0f};
        for (const Weight& w : ws) q += pts[w.light] * w.w;
        if (ws.size() == 3) {  // inside the hull: barycentric coordinates reproduce p (linear precision)
            EXPECT_NEAR(glm::length(q - p), 0.0f, 1e-3f);
            ++inside;
        }
    }
    EXPECT_GT(inside, 500);
}

TEST(DelaunayWeights, ACapturedPositionGetsOnlyItsOwnImage) {
    auto pts = randomPoints(40, 200, 120, 3);
    auto ip = Interpolator2D::build(pts, 200, 120);
    Weights ws;
    for (int i = 0; i < 40; ++i) {
        ip.weightsAt(pts[i], ws);
        float own = 0;
        for (const Weight& w : ws)
            if (w.light == i) own = w.w;
        EXPECT_NEAR(own, 1.0f, 1e-4f) << i;
    }
}

TEST(DelaunayWeights, OutsideTheHullTheNearestHullPointsEdgeIsUsed) {
    std::vector<glm::vec2> pts = {{50, 50}, {150, 50}, {150, 100}, {50, 100}, {100, 75}};
    auto ip = Interpolator2D::build(pts, 200, 120);
    Weights ws;
    ip.weightsAt({100, 10}, ws);  // above the top edge, half way
    ASSERT_EQ(ws.size(), 2u);
    expectPartitionOfUnity(ws);
    for (const Weight& w : ws) {
        EXPECT_TRUE(w.light == 0 || w.light == 1);
        EXPECT_NEAR(w.w, 0.5f, 1e-5f);
    }
    ip.weightsAt({5, 5}, ws);  // beyond a corner: the corner alone
    ASSERT_EQ(ws.size(), 1u);
    EXPECT_EQ(ws[0].light, 0);
}

TEST(DelaunayWeights, TheLookupImagesHoldEachPixelCentresWeights) {
    auto pts = randomPoints(30, 160, 90, 4);
    auto ip = Interpolator2D::build(pts, 160, 90);
    const Image& idx = ip.indexImage();
    const Image& wt = ip.weightImage();
    ASSERT_EQ(idx.width(), 160);
    Weights ws;
    for (int y = 0; y < 90; y += 7)
        for (int x = 0; x < 160; x += 5) {
            ip.weightsAt({x + 0.5f, y + 0.5f}, ws);
            float s = 0;
            for (int k = 0; k < 3; ++k) {
                const float w = wt.at<float>(x, y, k);
                EXPECT_GE(w, 0.0f);
                s += w;
                if (w > 0) {
                    const int light = static_cast<int>(idx.at<float>(x, y, k));
                    float expect = 0;
                    for (const Weight& e : ws)
                        if (e.light == light) expect = e.w;
                    EXPECT_NEAR(w, expect, 1e-6f);
                }
            }
            EXPECT_NEAR(s, 1.0f, 1e-5f);
        }
}

TEST(ShepardWeights, FollowTheInverseDistanceWithEpsilon) {
    std::vector<glm::vec2> pts = {{0, 0}, {10, 0}};
    auto ip = Interpolator2D::build(pts, 20, 20, Interpolation::Shepard, 2.0f);
    Weights ws;
    ip.weightsAt({2, 0}, ws);  // 1/(2+2) : 1/(8+2) = 10 : 4
    ASSERT_EQ(ws.size(), 2u);
    EXPECT_NEAR(ws[0].w, 10.0f / 14.0f, 1e-6f);
    EXPECT_NEAR(ws[1].w, 4.0f / 14.0f, 1e-6f);
    auto wide = Interpolator2D::build(pts, 20, 20, Interpolation::Shepard, 1000.0f);
    wide.weightsAt({2, 0}, ws);
    EXPECT_NEAR(ws[0].w, 0.5f, 0.01f) << "a large ε is diffuse";
}

TEST(DelaunayWeights, CollinearPositionsFallBackToShepard) {
    std::vector<glm::vec2> pts = {{10, 10}, {20, 10}, {30, 10}};
    auto ip = Interpolator2D::build(pts, 40, 20);
    EXPECT_FALSE(ip.usesDelaunay());
    Weights ws;
    ip.weightsAt({20, 15}, ws);
    expectPartitionOfUnity(ws);
}

TEST(Sculpt3D, TetrahedralWeightsAreAPartitionOfUnityWithLinearPrecision) {
    std::vector<glm::vec3> pos;
    std::vector<int> layers;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> ux(20, 180), uy(20, 100);
    for (int l = 0; l < 3; ++l)
        for (int i = 0; i < 25; ++i) {
            pos.push_back({ux(rng), uy(rng), 1.0f + 0.5f * l});
            layers.push_back(l);
        }
    Sculpt3D s(pos, layers, 200, 120, 100.0f);
    Weights ws;
    int inside = 0;
    std::uniform_real_distribution<float> ud(1.0f, 2.0f);
    for (int k = 0; k < 500; ++k) {
        const glm::vec3 p{ux(rng), uy(rng), ud(rng)};
        s.weightsAt(p, ws);
        expectPartitionOfUnity(ws);
        if (s.inside(p)) {
            ++inside;
            glm::vec3 q{0.0f};
            for (const Weight& w : ws) q += pos[w.light] * w.w;
            EXPECT_NEAR(glm::length(q - p), 0.0f, 1e-2f);
        }
    }
    EXPECT_GT(inside, 100);
    s.weightsAt(pos[30], ws);  // a captured position: its own light
    float own = 0;
    for (const Weight& w : ws)
        if (w.light == 30) own = w.w;
    EXPECT_NEAR(own, 1.0f, 1e-4f);
}

TEST(Sculpt3D, DepthComesFromTheRelativeLightSize) {
    auto d = depthsFromSizes({10, 10, 12, 5, 5}, {0, 0, 0, 1, 1});
    EXPECT_FLOAT_EQ(d[0], 1.0f);  // median size of layer 0 is 10
    EXPECT_FLOAT_EQ(d[3], 2.0f);  // half as large: twice as far
}

}  // namespace tl::lightpaint
