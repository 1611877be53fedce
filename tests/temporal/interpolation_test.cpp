// Displacement interpolation of shutter functions: accumulations, inverses, bisection, q, the
// search-space shrinking, the LUT and its error bound.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "temporal/interpolation.h"
#include "temporal/lut.h"
#include "temporal/shutter_function.h"

namespace tl::temporal {
namespace {

std::vector<float> interp(const std::vector<ShutterFunction>& s, std::vector<float> c, InterpolationParams p = {}) {
    ShutterSet set(s);
    std::vector<float> q(static_cast<std::size_t>(set.window()));
    set.interpolate(c, q, p);
    return q;
}

double sum(const std::vector<float>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

TEST(ShutterFunction, BoxDeltaExposure) {
    EXPECT_EQ(boxShutter(4).weights, (std::vector<float>{1, 1, 1, 1}));
    EXPECT_EQ(boxShutter(2, 5).weights, (std::vector<float>{1, 1, 0, 0, 0}));
    EXPECT_EQ(deltaShutter(3).weights, (std::vector<float>{0, 0, 0, 1}));
    EXPECT_EQ(deltaShutter(1, 4).window(), 4);
    EXPECT_DOUBLE_EQ(boxShutter(6, 16).exposure(), 6.0);
}

TEST(Accumulation, KnotsUnitIntervals) {
    ShutterFunction s{{1.f, 0.f, 0.5f, 0.5f}};
    Accumulation a = accumulate(s);
    ASSERT_EQ(a.knots.size(), 5u);  // S(0…Τ+1), Τ = 3
    EXPECT_FLOAT_EQ(a.knots[0], 0.f);
    EXPECT_FLOAT_EQ(a.knots[1], 0.5f);
    EXPECT_FLOAT_EQ(a.knots[2], 0.5f);
    EXPECT_FLOAT_EQ(a.knots[3], 0.75f);
    EXPECT_FLOAT_EQ(a.knots[4], 1.f);
    EXPECT_DOUBLE_EQ(a.exposure, 2.0);
    // Inverse: binary search plus linear interpolation; flat parts jump.
    EXPECT_FLOAT_EQ(inverseAccumulation(a.knots, 0.25f, 0, 5).u, 0.5f);
    EXPECT_FLOAT_EQ(inverseAccumulation(a.knots, 0.5f, 0, 5).u, 2.f);
    EXPECT_FLOAT_EQ(inverseAccumulation(a.knots, 0.875f, 0, 5).u, 3.5f);
    EXPECT_FLOAT_EQ(inverseAccumulation(a.knots, 1.f, 0, 5).u, 4.f);
    EXPECT_TRUE(accumulate(ShutterFunction{{0.f, 0.f}}).closed());
}

TEST(Interpolation, SingleShutterIsExact) {
    for (const auto& s : {deltaShutter(0, 16), deltaShutter(15, 16), boxShutter(8, 16), ShutterFunction{{0.2f, 1.f, 0.f, 0.7f}}})
        EXPECT_EQ(interp({s}, {1.f}), s.weights);
    // Two shutters, all weight on one: that one exactly.
    EXPECT_EQ(interp({deltaShutter(0, 16), deltaShutter(15, 16)}, {0.f, 1.f}), deltaShutter(15, 16).weights);
}

TEST(Interpolation, TwoDeltasGiveADeltaHalfway) {
    auto q = interp({deltaShutter(0, 16), deltaShutter(15, 16)}, {0.5f, 0.5f});
    // A delta at 7.5: the unit interval [7.5, 8.5] splits between frames 7 and 8.
    for (int t = 0; t < 16; ++t) {
        if (t == 7 || t == 8) EXPECT_NEAR(q[t], 0.5, std::ldexp(1.0, -9)) << t;
        else EXPECT_EQ(q[t], 0.f) << t;  // never frames 0 and 15
    }
    EXPECT_NEAR(sum(q), 1.0, 1e-6);
    // 25/75: a delta at 11.25.
    auto r = interp({deltaShutter(0, 16), deltaShutter(15, 16)}, {0.25f, 0.75f});
    EXPECT_NEAR(r[11], 0.75, 2e-3);
    EXPECT_NEAR(r[12], 0.25, 2e-3);
}

TEST(Interpolation, BoxesOfFourAndTwelveGiveABoxOfEight) {
    auto q = interp({boxShutter(4, 16), boxShutter(12, 16)}, {0.5f, 0.5f});
    EXPECT_NEAR(sum(q), 8.0, 1e-5);  // e(q) = 0.5·4 + 0.5·12
    for (int t = 0; t < 8; ++t) EXPECT_NEAR(q[t], 1.0, 8 * std::ldexp(1.0, -9)) << t;
    for (int t = 8; t < 16; ++t) EXPECT_NEAR(q[t], 0.0, 8 * std::ldexp(1.0, -9)) << t;
}

TEST(Interpolation, SumIsExposureAndWeightsNonNegative) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> U(0.f, 1.f);
    for (int trial = 0; trial < 200; ++trial) {
        int W = 2 + trial % 40;
        int N = 2 + trial % 4;
        std::vector<ShutterFunction> s(static_cast<std::size_t>(N));
        for (auto& f : s) {
            f.weights.resize(static_cast<std::size_t>(W));
            for (auto& w : f.weights) w = U(rng) < 0.5f ? 0.f : U(rng);
            f.weights[static_cast<std::size_t>(trial % W)] = 1.f;
        }
        std::vector<float> c(static_cast<std::size_t>(N));
        double cs = 0;
        for (auto& x : c) cs += (x = U(rng));
        double e = 0;
        for (int i = 0; i < N; ++i) e += c[i] / cs * s[i].exposure();
        auto q = interp(s, c);
        EXPECT_NEAR(sum(q), e, 1e-4 * e);
        for (float v : q) EXPECT_GE(v, 0.f);
    }
}

TEST(Interpolation, ClosedShutterCountsOnlyInExposure) {
    ShutterFunction closed{std::vector<float>(8, 0.f)};
    auto q = interp({boxShutter(4, 8), closed}, {0.5f, 0.5f});
    // The open shutter alone decides the shape; e(q) = 0.5·4.
    for (int t = 0; t < 4; ++t) EXPECT_FLOAT_EQ(q[t], 0.5f);
    for (int t = 4; t < 8; ++t) EXPECT_FLOAT_EQ(q[t], 0.f);
    EXPECT_EQ(interp({closed, closed}, {0.3f, 0.7f}), std::vector<float>(8, 0.f));
}

TEST(Interpolation, BisectionErrorAtMostTwoToMinusTen) {
    // Q⁻¹ is affine here (two deltas: 7.5 + z), so Q(u) = clamp(u − 7.5, 0, 1) exactly.
    ShutterSet set(std::vector<ShutterFunction>{deltaShutter(0, 16), deltaShutter(15, 16)});
    float c[2] = {0.5f, 0.5f};
    double worst = 0;
    for (double ud = 7.3; ud <= 8.7; ud += 1.0 / 97) {
        float u = static_cast<float>(ud);
        double exact = std::clamp(double(u) - 7.5, 0.0, 1.0);
        worst = std::max(worst, std::abs(set.evaluateQ(c, u) - exact));
    }
    EXPECT_LE(worst, std::ldexp(1.0, -10));
    EXPECT_GT(worst, std::ldexp(1.0, -13));  // nine steps really are nine steps
    // More iterations for HDR: 16 steps reach 2^-17.
    double worst16 = 0;
    for (double ud = 7.5; ud <= 8.5; ud += 1.0 / 97) {
        float u = static_cast<float>(ud);
        worst16 = std::max(worst16, std::abs(set.evaluateQ(c, u, 16) - std::clamp(double(u) - 7.5, 0.0, 1.0)));
    }
    EXPECT_LE(worst16, std::ldexp(1.0, -17));
}

TEST(Interpolation, ShrinkingEqualsNaiveAndSearchesLess) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(0.f, 1.f);
    std::vector<ShutterFunction> s;
    for (int i = 0; i < 4; ++i) {
        ShutterFunction f;
        f.weights.resize(64);
        for (auto& w : f.weights) w = U(rng);
        s.push_back(f);
    }
    ShutterSet set(s);
    std::uint64_t naive = 0, shrink = 0;
    for (int trial = 0; trial < 50; ++trial) {
        std::vector<float> c = {U(rng), U(rng), U(rng), U(rng)};
        std::vector<float> a(64), b(64);
        ShutterSet::searchSteps() = 0;
        set.interpolate(c, a, {9, false});
        naive += ShutterSet::searchSteps();
        ShutterSet::searchSteps() = 0;
        set.interpolate(c, b, {9, true});
        shrink += ShutterSet::searchSteps();
        EXPECT_EQ(a, b);
    }
    EXPECT_LT(shrink * 10, naive * 7) << "shrink " << shrink << " naive " << naive;  // ≥ 30 % fewer steps
}

TEST(Interpolation, KeyframedShutterWeights) {
    auto m = interpolateShutters(deltaShutter(0, 9), deltaShutter(8, 9), 0.5f);
    EXPECT_NEAR(m.weights[4], 1.0, 2e-3);  // displaced to frame 4, not half of 0 and 8
    EXPECT_EQ(m.weights[0], 0.f);
    EXPECT_EQ(interpolateShutters(boxShutter(2, 9), boxShutter(6, 9), 0.f), boxShutter(2, 9));
    EXPECT_EQ(interpolateShutters(boxShutter(2, 9), boxShutter(6, 9), 1.f), boxShutter(6, 9));
}

/// Max over u of |Q_a(u) − Q_b(u)|, from q with exposure e.
double cumulativeDistance(const std::vector<float>& a, const std::vector<float>& b, double e) {
    double qa = 0, qb = 0, worst = 0;
    for (std::size_t t = 0; t < a.size(); ++t) {
        qa += a[t] / e;
        qb += b[t] / e;
        worst = std::max(worst, std::abs(qa - qb));
    }
    return worst;
}

void checkLut(const std::vector<ShutterFunction>& s, int resolution, double expectTight) {
    ShutterSet set(s);
    ShutterLut lut(set, resolution);
    const int N = set.count(), W = set.window();
    std::mt19937 rng(11 + N);
    std::uniform_real_distribution<float> U(0.f, 1.f);
    double worstQ = 0, worstW = 0;
    for (int trial = 0; trial < 400; ++trial) {
        std::vector<float> c(static_cast<std::size_t>(N));
        float cs = 0;
        for (auto& x : c) cs += (x = U(rng));
        for (auto& x : c) x /= cs;
        std::vector<float> exact(static_cast<std::size_t>(W)), tab(static_cast<std::size_t>(W));
        double e = set.interpolate(c, exact);
        lut.lookup(c.data(), tab.data());
        worstQ = std::max(worstQ, cumulativeDistance(exact, tab, e));
        for (int t = 0; t < W; ++t) worstW = std::max(worstW, double(std::abs(exact[t] - tab[t])));
        EXPECT_NEAR(sum(tab), e, 1e-4 * e);
    }
    EXPECT_LE(worstQ, lut.cumulativeBound());
    EXPECT_LE(worstW, lut.weightBound());
    EXPECT_LE(worstQ, expectTight) << "bound " << lut.cumulativeBound();
    // The corners are the shutters themselves.
    for (int i = 0; i < N; ++i) {
        std::vector<float> c(static_cast<std::size_t>(N), 0.f), tab(static_cast<std::size_t>(W));
        c[static_cast<std::size_t>(i)] = 1.f;
        lut.lookup(c.data(), tab.data());
        EXPECT_EQ(tab, s[static_cast<std::size_t>(i)].weights);
    }
}

TEST(ShutterLut, TwoShuttersWithinBound) {
    checkLut({deltaShutter(0, 16), deltaShutter(15, 16)}, 0, 5e-3);
    checkLut({boxShutter(4, 16), boxShutter(12, 16)}, 0, 5e-3);
}

TEST(ShutterLut, ThreeAndFourShuttersWithinBound) {
    checkLut({deltaShutter(0, 16), boxShutter(8, 16), deltaShutter(15, 16)}, 0, 0.02);
    checkLut({deltaShutter(0, 9), boxShutter(9), deltaShutter(8, 9), ShutterFunction{{1, 0, 1, 0, 1, 0, 1, 0, 1}}}, 0,
             0.05);
    ShutterLut l(ShutterSet(std::vector<ShutterFunction>{deltaShutter(0, 16), deltaShutter(15, 16)}));
    EXPECT_NEAR(l.cumulativeBound(), 15.0 / 1024 + std::ldexp(1.0, -9), 1e-6);  // D = 15, R = 1024
}

}  // namespace
}  // namespace tl::temporal
