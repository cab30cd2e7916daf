// The explore vantage (tools/explore_vantage.hpp): beside the longest wall's nearer end on the
// vessel's side; with `axis`, on a side-wall pair's mid-line beyond its nearer end; the other end
// once a vantage is reached.
#include "berth/mppi/tools/explore_vantage.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace berth::mppi {
namespace {

// The paper's slip at (10, -5), 6 m long here: north and south side walls, back at x = 13.
const Segment kNorth{{7.0, -3.0}, {13.0, -3.0}};
const Segment kSouth{{7.0, -7.0}, {13.0, -7.0}};
const Segment kBack{{13.0, -3.0}, {13.0, -7.0}};

TEST(ExploreVantage, BesideTheNearerEndOfTheLongestWallOnTheVesselsSide) {
  ExploreVantage e;
  Pose2 v;
  ASSERT_TRUE(e.next({8.0, 0.0}, {kBack, kNorth}, v));  // north of the slip, nearer the west end
  EXPECT_NEAR(v.x, 7.0 - 2.5, 1e-12);
  EXPECT_NEAR(v.y, -3.0 + 2.0, 1e-12);
  EXPECT_NEAR(v.psi, std::atan2(-2.0, 2.5), 1e-12);  // looking at the wall's end
  EXPECT_FALSE(e.next({8.0, 0.0}, {Segment{{0, 0}, {0.3, 0}}}, v));  // nothing 0.5 m long
}

TEST(ExploreVantage, ReachingAVantageTriesTheOtherEnd) {
  ExploreVantage e;
  Pose2 v;
  ASSERT_TRUE(e.next({8.0, 0.0}, {kNorth}, v));
  ASSERT_TRUE(e.next({v.x, v.y}, {kNorth}, v));  // there: the east end next
  EXPECT_NEAR(v.x, 13.0 + 2.5, 1e-12);
  EXPECT_NEAR(v.y, -1.0, 1e-12);
  e.reset();
  ASSERT_TRUE(e.next({8.0, 0.0}, {kNorth}, v));
  EXPECT_NEAR(v.x, 4.5, 1e-12);
}

TEST(ExploreVantage, WithAxisASideWallPairIsLookedAlongFromBeyondItsEnd) {
  ExploreVantage e({2.5, 2.0, 0.6, true});
  Pose2 v;
  ASSERT_TRUE(e.next({8.0, 0.0}, {kNorth, kSouth, kBack}, v));
  EXPECT_NEAR(v.x, 7.0 - 2.5, 1e-12);  // on the mid-line y = -5, in front of the west end
  EXPECT_NEAR(v.y, -5.0, 1e-12);
  EXPECT_NEAR(std::abs(v.psi), 0.0, 1e-12);  // looking along it, into the slip
  // Without axis: beside the north wall's end, where the long wall hides the back.
  ExploreVantage plain;
  ASSERT_TRUE(plain.next({8.0, 0.0}, {kNorth, kSouth, kBack}, v));
  EXPECT_NEAR(v.y, -1.0, 1e-12);
}

TEST(ExploreVantage, OnlyPairsThatCouldBeASlipsSides) {
  Segment mid;
  EXPECT_TRUE(sideWallPairMidline({kNorth, kSouth}, mid));
  EXPECT_NEAR(mid.a.y(), -5.0, 1e-12);
  EXPECT_NEAR(std::min(mid.a.x(), mid.b.x()), 7.0, 1e-12);
  EXPECT_NEAR(std::max(mid.a.x(), mid.b.x()), 13.0, 1e-12);
  EXPECT_FALSE(sideWallPairMidline({kNorth, kBack}, mid));                              // perpendicular
  EXPECT_FALSE(sideWallPairMidline({kNorth, Segment{{7, -12.5}, {13, -12.5}}}, mid));  // 9.5 m apart
  EXPECT_FALSE(sideWallPairMidline({kNorth, Segment{{7, -3.5}, {13, -3.5}}}, mid));    // 0.5 m apart
  EXPECT_FALSE(sideWallPairMidline({kNorth, Segment{{20, -7}, {26, -7}}}, mid));       // no overlap
}

}  // namespace
}  // namespace berth::mppi
