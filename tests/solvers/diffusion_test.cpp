#include "solvers/diffusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/document/fields.h"
#include "core/geometry/raster.h"
#include "solvers/reference.h"
#include "support/test_support.h"

namespace tl::solvers {
namespace {

Image solve(const Image& mask, const Image& values, DiffusionParams p = {}, DiffusionStats* stats = nullptr) {
    SilentProgress progress;
    auto r = diffuse(mask, values, p, progress, stats);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? std::move(*r) : Image();
}

DiffusionParams convergedParams() {
    DiffusionParams p;
    p.converged = true;
    p.tolerance = 1e-6;
    return p;
}

struct Errors {
    double mean = 0.0, max = 0.0;
};
Errors compare(const Image& a, const Image& b) {
    Errors e;
    double sum = 0.0;
    std::size_t n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width() * a.channels(); ++x) {
            const double d = std::abs(double(a.row<float>(y)[x]) - b.row<float>(y)[x]);
            sum += d;
            e.max = std::max(e.max, d);
            ++n;
        }
    e.mean = sum / double(n);
    return e;
}

TEST(Diffusion, ReproducesConstraintsExactly) {
    const int w = 97, h = 61;  // odd sizes: blocks on the last row and column are partial
    Image mask(w, h, 1, PixelType::U8);
    Image values = test::noiseImage(3, w, h, 3, PixelType::Float, -2.0f, 5.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (test::noiseSample(9, x, y, 0, 0.0f, 1.0f) < 0.07f) mask.at<std::uint8_t>(x, y) = 255;
    for (bool converged : {false, true}) {
        DiffusionParams p;
        p.converged = converged;
        const Image out = solve(mask, values, p);
        int constraints = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (mask.at<std::uint8_t>(x, y)) {
                    ++constraints;
                    for (int c = 0; c < 3; ++c) ASSERT_EQ(out.at<float>(x, y, c), values.at<float>(x, y, c));
                }
        EXPECT_GT(constraints, 300);
    }
}

TEST(Diffusion, ZeroValuedConstraintIsAConstraint) {
    // A constraint of 0 in the left column and of 1 in the right one: the solution is the ramp
    // between them; were 0 "no constraint", everything would be 1.
    const int w = 65, h = 20;
    Image mask(w, h, 1, PixelType::Float), values(w, h, 1, PixelType::Float);
    for (int y = 0; y < h; ++y) {
        mask.at<float>(0, y) = 1.0f;
        mask.at<float>(w - 1, y) = 1.0f;
        values.at<float>(w - 1, y) = 1.0f;
    }
    const Image pass = solve(mask, values);
    const Image exact = solve(mask, values, convergedParams());
    for (int x = 0; x < w; ++x) {
        EXPECT_NEAR(exact.at<float>(x, 10), float(x) / float(w - 1), 1e-4f) << x;
        EXPECT_NEAR(pass.at<float>(x, 10), float(x) / float(w - 1), 0.2f) << x;  // the text's pass: 0.153 measured
    }
    EXPECT_LT(pass.at<float>(2, 10), 0.1f);
}

TEST(Diffusion, EnclosedRegionDoesNotLeak) {
    // Fig. 4.7: a value-1 disc inside a 3 px ring of value 0; a value-0.5 bar elsewhere. By the
    // maximum principle nothing outside the ring exceeds 0.5.
    const int w = 160, h = 120;
    Image mask(w, h, 1, PixelType::Float), values(w, h, 1, PixelType::Float);
    std::vector<glm::vec2> ring;
    for (int k = 0; k <= 40; ++k) {
        const float t = 6.2831853f * float(k) / 40.0f;
        ring.push_back({60.0f + 30.0f * std::cos(t), 60.0f + 30.0f * std::sin(t)});
    }
    Image ringMask = strokeMask(w, h, ring, 3.0f);
    std::vector<glm::vec2> disc;
    for (int k = 0; k < 20; ++k) {
        const float t = 6.2831853f * float(k) / 20.0f;
        disc.push_back({60.0f + 20.0f * std::cos(t), 60.0f + 20.0f * std::sin(t)});
    }
    Image discMask = lassoMask(w, h, disc);
    const std::vector<glm::vec2> bar = {{130.0f, 20.0f}, {130.0f, 100.0f}};
    Image barMask = strokeMask(w, h, bar, 4.0f);
    Image outside(w, h, 1, PixelType::U8);  // pixels outside the ring's outer edge
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float r = std::hypot(x + 0.5f - 60.0f, y + 0.5f - 60.0f);
            outside.at<std::uint8_t>(x, y) = r > 32.5f;
            if (ringMask.at<float>(x, y) > 0.5f) mask.at<float>(x, y) = 1.0f;  // value 0
            if (discMask.at<float>(x, y) > 0.5f) mask.at<float>(x, y) = values.at<float>(x, y) = 1.0f;
            if (barMask.at<float>(x, y) > 0.5f) {
                mask.at<float>(x, y) = 1.0f;
                values.at<float>(x, y) = 0.5f;
            }
        }
    const Image pass = solve(mask, values);
    const Image exact = solve(mask, values, convergedParams());
    float passMax = 0.0f, exactMax = 0.0f, annulusGap = 0.0f;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (outside.at<std::uint8_t>(x, y)) {
                passMax = std::max(passMax, pass.at<float>(x, y));
                exactMax = std::max(exactMax, exact.at<float>(x, y));
            } else {
                annulusGap = std::max(annulusGap, std::abs(pass.at<float>(x, y) - exact.at<float>(x, y)));
            }
        }
    EXPECT_LE(exactMax, 0.5f + 1e-5f);
    EXPECT_LE(passMax, 0.5f + 1e-3f);
    EXPECT_LT(annulusGap, 0.15f);  // inside, the pass stays near the direct solve (0.09 measured)
}

TEST(Diffusion, NearbyConstraintsStaySeparated) {
    // Two full-height lines 4 px apart, 0 and 1: left of the first everything is 0, right of the
    // second everything is 1, and between them a ramp.
    const int w = 96, h = 64;
    Image mask(w, h, 1, PixelType::U8), values(w, h, 1, PixelType::Float);
    for (int y = 0; y < h; ++y) {
        mask.at<std::uint8_t>(40, y) = mask.at<std::uint8_t>(44, y) = 255;
        values.at<float>(44, y) = 1.0f;
    }
    for (bool converged : {false, true}) {
        DiffusionParams p;
        p.converged = converged;
        const Image out = solve(mask, values, p);
        const float tol = converged ? 1e-4f : 0.05f;  // the pass: 0.032 measured at the far corner
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < 40; ++x) ASSERT_NEAR(out.at<float>(x, y), 0.0f, tol) << x << "," << y;
            for (int x = 45; x < w; ++x) ASSERT_NEAR(out.at<float>(x, y), 1.0f, tol) << x << "," << y;
            for (int x = 41; x < 44; ++x)
                ASSERT_NEAR(out.at<float>(x, y), float(x - 40) / 4.0f, converged ? 1e-4f : 0.15f) << x << "," << y;  // pass: 0.13
            ASSERT_LT(out.at<float>(41, y), out.at<float>(42, y));
            ASSERT_LT(out.at<float>(42, y), out.at<float>(43, y));
        }
    }
}

/// Max |second difference| (x and y) over pixels at least `margin` px from every constraint.
float maxSecondDifference(const Image& u, const Image& mask, int margin) {
    float worst = 0.0f;
    for (int y = margin; y < u.height() - margin; ++y)
        for (int x = margin; x < u.width() - margin; ++x) {
            bool near = false;
            for (int dy = -margin; dy <= margin && !near; ++dy)
                for (int dx = -margin; dx <= margin && !near; ++dx) near = mask.at<std::uint8_t>(x + dx, y + dy) != 0;
            if (near) continue;
            for (int c = 0; c < u.channels(); ++c) {
                const float dxx = u.at<float>(x - 1, y, c) + u.at<float>(x + 1, y, c) - 2 * u.at<float>(x, y, c);
                const float dyy = u.at<float>(x, y - 1, c) + u.at<float>(x, y + 1, c) - 2 * u.at<float>(x, y, c);
                worst = std::max({worst, std::abs(dxx), std::abs(dyy)});
            }
        }
    return worst;
}

TEST(Diffusion, PaperPatternIsSmoothAndCloseToTheDirectSolve) {
    const DiffusionProblem p = paperTestPattern(240, 135, 4);
    auto ref = referenceDiffuse(p.mask, p.constraints);
    ASSERT_TRUE(ref.ok()) << ref.error().message;
    DiffusionStats stats;
    const Image pass = solve(p.mask, p.constraints, {}, &stats);
    const Image exact = solve(p.mask, p.constraints, convergedParams());
    const Errors passErr = compare(pass, *ref), exactErr = compare(exact, *ref);
    // Numbers measured on this pattern (docs/solvers.md), with a margin.
    EXPECT_LT(passErr.mean, 0.02);
    EXPECT_LT(passErr.max, 0.15);
    EXPECT_LT(exactErr.max, 2.5e-4);  // tolerance 1e-6: 1.2e-4 measured
    // Smoothness away from constraints: the direct solve's own second differences, and a bound
    // for the text's pass, whose replication steps two Jacobi iterations only partly smooth.
    const float refCurv = maxSecondDifference(*ref, p.mask, 3);
    EXPECT_LT(maxSecondDifference(exact, p.mask, 3), refCurv + 1e-3f);
    EXPECT_LT(maxSecondDifference(pass, p.mask, 3), 0.05f);  // 0.032 measured
    EXPECT_LT(refCurv, 0.02f);
    EXPECT_GT(stats.relativeResidual, 0.0);
}

TEST(Diffusion, ConvergedMeetsItsTolerance) {
    const DiffusionProblem p = paperTestPattern(200, 150, 2);
    DiffusionParams params;
    params.converged = true;
    params.tolerance = 1e-5;
    DiffusionStats stats;
    solve(p.mask, p.constraints, params, &stats);
    EXPECT_LT(stats.relativeResidual, 1e-5);
    EXPECT_GE(stats.cycles, 1);
    EXPECT_LE(stats.cycles, 20);
}

// Two constraint lines, 0 on the top row and 1 on the bottom one: the solution is the ramp
// y / (h − 1) exactly (the 5-point equation holds for a linear function). The text's pass lags it
// by up to 0.14 in the middle; the V-cycles alone, whose coarse grids turn each line into a wall of
// fixed cells, were still 9e-3 off after 3 cycles; CG preconditioned by them is within 1e-3 in
// three iterations (docs/solvers.md).
TEST(Diffusion, ConvergedIsAccurateOnARampBetweenTwoLinesInAFewIterations) {
    const int w = 480, h = 270;
    Image mask(w, h, 1, PixelType::U8), values(w, h, 2, PixelType::Float);
    for (int x = 0; x < w; ++x) {
        mask.at<std::uint8_t>(x, 0) = mask.at<std::uint8_t>(x, h - 1) = 255;
        values.at<float>(x, 0, 0) = 1.f;  // channel 0 falls, channel 1 rises
        values.at<float>(x, h - 1, 1) = 1.f;
    }
    auto worst = [&](const Image& u) {
        double e = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; x += 3) {
                const double ramp = double(y) / (h - 1);
                e = std::max({e, std::abs(u.at<float>(x, y, 1) - ramp), std::abs(u.at<float>(x, y, 0) - (1 - ramp))});
            }
        return e;
    };
    const double pass = worst(solve(mask, values));
    EXPECT_GT(pass, 0.1);  // 0.142 measured
    DiffusionParams p;
    p.converged = true;
    p.tolerance = 1e-4;
    DiffusionStats stats;
    const Image u = solve(mask, values, p, &stats);
    EXPECT_LT(worst(u), 1.5e-3);  // 6e-4 measured
    EXPECT_LE(stats.cycles, 4);   // 3 measured
    EXPECT_LT(stats.relativeResidual, 2e-4);
    p.tolerance = 1e-6;
    EXPECT_LT(worst(solve(mask, values, p, &stats)), 2e-4);  // 6e-5 measured
    EXPECT_LE(stats.cycles, 12);
}

TEST(Diffusion, ChannelsAreIndependent) {
    const DiffusionProblem p = paperTestPattern(131, 77, 4);
    const Image all = solve(p.mask, p.constraints);
    for (int c = 0; c < 4; ++c) {
        Image one(131, 77, 1, PixelType::Float);
        for (int y = 0; y < 77; ++y)
            for (int x = 0; x < 131; ++x) one.at<float>(x, y) = p.constraints.at<float>(x, y, c);
        const Image single = solve(p.mask, one);
        for (int y = 0; y < 77; ++y)
            for (int x = 0; x < 131; ++x) ASSERT_EQ(single.at<float>(x, y), all.at<float>(x, y, c)) << c;
    }
}

TEST(Diffusion, SmallAndDegenerateSizes) {
    for (auto [w, h] : {std::pair{1, 1}, {2, 1}, {1, 9}, {2, 2}, {3, 3}, {17, 1}, {5, 33}}) {
        Image mask(w, h, 1, PixelType::U8), values(w, h, 1, PixelType::Float);
        mask.at<std::uint8_t>(0, 0) = 255;
        values.at<float>(0, 0) = 0.75f;
        const Image out = solve(mask, values, convergedParams());
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) ASSERT_NEAR(out.at<float>(x, y), 0.75f, 1e-5f) << w << "x" << h;
    }
}

TEST(Diffusion, NoConstraintGivesZero) {
    Image mask(40, 30, 1, PixelType::U8);
    Image values = test::noiseImage(1, 40, 30, 2, PixelType::Float, 0.0f, 1.0f);  // ignored: no mask
    for (bool converged : {false, true}) {
        DiffusionParams p;
        p.converged = converged;
        const Image out = solve(mask, values, p);
        for (int y = 0; y < 30; ++y)
            for (int x = 0; x < 80; ++x) ASSERT_EQ(out.row<float>(y)[x], 0.0f);
    }
}

TEST(Diffusion, NonFiniteConstraintIsAnError) {
    Image mask(8, 8, 1, PixelType::U8), values(8, 8, 1, PixelType::Float);
    values.at<float>(5, 5) = std::numeric_limits<float>::quiet_NaN();  // not a constraint: ignored
    mask.at<std::uint8_t>(1, 1) = 255;
    SilentProgress progress;
    EXPECT_TRUE(diffuse(mask, values, {}, progress).ok());
    values.at<float>(1, 1) = std::numeric_limits<float>::infinity();
    auto r = diffuse(mask, values, {}, progress);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("(1, 1)"), std::string::npos) << r.error().message;
}

TEST(Diffusion, MismatchedShapesAreRefused) {
    Image mask(8, 8, 1, PixelType::U8), values(8, 9, 1, PixelType::Float), five(8, 8, 2, PixelType::U8);
    SilentProgress progress;
    EXPECT_FALSE(diffuse(mask, values, {}, progress).ok());
    EXPECT_FALSE(diffuse(five, five, {}, progress).ok());
}

TEST(Diffusion, CancelledProgressStops) {
    const DiffusionProblem p = paperTestPattern(64, 64, 1);
    SilentProgress progress;
    progress.cancel();
    auto r = diffuse(p.mask, p.constraints, {}, progress);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().kind, ErrorKind::Cancelled);
}

TEST(Diffusion, ParamsRoundTripThroughJson) {
    DiffusionParams p;
    p.converged = true;
    p.jacobiLarge = 3;
    const nlohmann::json j = writeFields(p);
    EXPECT_EQ(j["jacobi_small"], 6);
    DiffusionParams q;
    ASSERT_TRUE(readFields(j, q, JsonLocation{"shot.json", ""}).ok());
    EXPECT_TRUE(q.converged);
    EXPECT_EQ(q.jacobiLarge, 3);
    nlohmann::json bad = j;
    bad["jacobi_small"] = -1;
    EXPECT_FALSE(readFields(bad, q, JsonLocation{"shot.json", ""}).ok());
}

}  // namespace
}  // namespace tl::solvers
