// The berth map and the chooser (issue #14): ids over scans, the pairing of views with berths,
// the choice of a berth by rule (berth_map.hpp).
#include "berth/perception/berth_map.hpp"

#include <gtest/gtest.h>

#include <string>

namespace berth::perception {
namespace {

SlipObservation slipAt(double x, double y, bool occupied, double width = 3.3, double length = 4.0) {
  SlipObservation o;
  o.pose = {x, y, 0.0};
  o.clear_width = width;
  o.length = length;
  o.occupied = occupied;
  o.inner_faces = true;
  return o;
}

TEST(BerthMap, KeepsIdsAcrossScansAndReportsOnlyConfirmedBerths) {
  BerthMap map;
  for (int k = 0; k < 3; ++k) {
    const double jitter = 0.02 * k;
    const auto ids = map.update(0.2 * k, {slipAt(18.0 + jitter, 6.25, false), slipAt(18.0, 3.0 - jitter, true)});
    ASSERT_EQ(ids.size(), 2u);
    EXPECT_EQ(ids[0], 1);
    EXPECT_EQ(ids[1], 2);
    EXPECT_EQ(map.berths()[0].confirmed(map.config()), k == 2);
  }
  EXPECT_NEAR(map.berths()[0].pose.x, 18.02, 1e-9);  // the mean of its observations
  EXPECT_TRUE(map.berths()[1].occupied);
  // A slip 1.5 m away is another berth.
  EXPECT_EQ(map.update(1.0, {slipAt(18.0, 4.5, false)}).front(), 3);
}

// Seed 1032 of the marina campaign: in one scan a phantom 0.7 m off the chosen berth came before
// the berth's own view; taken in the views' order it took the berth (moving it 0.7 m), the true
// view started another, and the chosen berth was never seen again: the vessel stopped short.
TEST(BerthMap, AStrayViewNearABerthDoesNotTakeItFromItsOwnView) {
  BerthMap map;
  for (int k = 0; k < 3; ++k) map.update(0.2 * k, {slipAt(18.0, -7.7, false)});
  const auto ids = map.update(0.6, {slipAt(18.35, -7.1, false), slipAt(18.02, -7.7, false)});
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(ids[1], 1);  // the nearer view keeps the berth
  EXPECT_EQ(ids[0], 2);  // the stray one is another
  EXPECT_NEAR(map.find(1)->pose.y, -7.7, 1e-9);
}

TEST(BerthChooser, TakesTheNearestFreeBerthThatFitsAndLeavesOneFoundOccupied) {
  BerthMap map;
  const Footprint vessel{1.5, 1.0};
  BerthChooser chooser("nearest_free", vessel);
  const Pose2 at{10.0, 3.0, 0.0};
  for (int k = 0; k < 3; ++k) map.update(0.2 * k, {slipAt(18, 3, true), slipAt(18, 6.5, false), slipAt(18, -1, false, 1.2)});
  EXPECT_EQ(chooser.update(map, at), 2);  // 1 is occupied, 3 is too narrow for a 1 m beam with 0.3 m margins
  EXPECT_TRUE(chooser.changed());
  EXPECT_NE(chooser.reason().find("nearest free"), std::string::npos) << chooser.reason();
  // Berth 2 turns out occupied (by majority of its recent observations): the next one is taken.
  for (int k = 0; k < 25; ++k) map.update(1.0 + 0.2 * k, {slipAt(18, 6.5, true), slipAt(18, 10, false)});
  EXPECT_EQ(chooser.update(map, at), 4);
  EXPECT_NE(chooser.reason().find("B2 is occupied"), std::string::npos) << chooser.reason();
  // Asked for by id: that one while it is free and fits, else the nearest free.
  chooser.setRule("B4");
  EXPECT_EQ(chooser.update(map, at), 4);
  chooser.setRule("B1");
  EXPECT_EQ(chooser.update(map, at), 4);
  EXPECT_NE(chooser.reason().find("B1 is occupied"), std::string::npos) << chooser.reason();
}

TEST(BerthChooser, RefusesABadRuleByName) {
  EXPECT_FALSE(targetRuleProblem("nearest_free"));
  EXPECT_FALSE(targetRuleProblem("B12"));
  for (const char* bad : {"", "B", "B0", "S1", "nearest", "B1x"}) {
    const auto problem = targetRuleProblem(bad);
    ASSERT_TRUE(problem) << bad;
    EXPECT_NE(problem->find("nearest_free, nearest_alongside or a berth id B<n>"), std::string::npos) << *problem;
  }
}

}  // namespace
}  // namespace berth::perception
