#include <gtest/gtest.h>

#include "retime/timemap.h"

namespace tl::retime {

TEST(TimeMap, NoKeysIsTheIdentity) {
    for (double t : {0.0, 3.0, 17.5}) EXPECT_EQ(evaluateTimeMap({}, t), t);
}

TEST(TimeMap, ShiftAddsDeltaFromItsKeyOn) {
    const std::vector<TimeKey> k{{10, -12, 1}};
    EXPECT_EQ(evaluateTimeMap(k, 5), 5);  // before the first key: the object's own timing
    EXPECT_EQ(evaluateTimeMap(k, 10), -2);
    EXPECT_EQ(evaluateTimeMap(k, 30), 18);
}

TEST(TimeMap, SpeedIsMeasuredFromTheKeySoItDoesNotJump) {
    const std::vector<TimeKey> k{{0, 0, 1}, {10, 0, 0.5}};
    EXPECT_EQ(evaluateTimeMap(k, 9), 9);
    EXPECT_EQ(evaluateTimeMap(k, 10), 10);  // the text's δ + tρ would give 5 here
    EXPECT_EQ(evaluateTimeMap(k, 14), 12);
}

TEST(TimeMap, ADiscontinuousMapJumps) {
    const std::vector<TimeKey> k{{0, 0, 1}, {8, 20, 1}, {12, -8, 2}};
    EXPECT_EQ(evaluateTimeMap(k, 7), 7);
    EXPECT_EQ(evaluateTimeMap(k, 8), 28);
    EXPECT_EQ(evaluateTimeMap(k, 11), 31);
    EXPECT_EQ(evaluateTimeMap(k, 12), 4);
    EXPECT_EQ(evaluateTimeMap(k, 13), 6);
}

TEST(TimeMap, FreezeHoldsOneInputFrame) {
    const auto k = freezeKeys(5, 9);
    for (double t : {5.0, 6.0, 40.0}) EXPECT_EQ(evaluateTimeMap(k, t), 9);
    EXPECT_EQ(evaluateTimeMap(k, 4), 4);
}

TEST(TimeMap, LoopRepeatsItsRange) {
    const auto k = loopKeys(10, 3, 7, 30);  // output 10.. shows 3,4,5,6,3,4,5,6,...
    ASSERT_EQ(k.size(), 5u);
    const int want[] = {3, 4, 5, 6, 3, 4, 5, 6, 3};
    for (int i = 0; i < 9; ++i) EXPECT_EQ(evaluateTimeMap(k, 10 + i), want[i]) << i;
}

TEST(TimeMap, NearestRoundsHalfUpAndClampsToTheClip) {
    EXPECT_EQ(nearestFrame(2.49, 10), 2);
    EXPECT_EQ(nearestFrame(2.5, 10), 3);
    EXPECT_EQ(nearestFrame(-3, 10), 0);
    EXPECT_EQ(nearestFrame(12, 10), 9);
}

}  // namespace tl::retime
