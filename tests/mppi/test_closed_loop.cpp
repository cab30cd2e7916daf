#include "closed_loop.hpp"

#include <gtest/gtest.h>

using namespace berth;
using namespace berth::mppi;

// Library-only docking with the true dock pose, berth profile as shipped. 70 s: it docks in ~30 s.
TEST(ClosedLoop, DocksFromTheFront) {
  const auto cfg = loop::loadConfig(defaultConfigFile(Profile::kBerth), {"mppi.threads=1"});
  const auto r = loop::runClosedLoop(cfg, {5.0, -6.0, 0.3, 0, 0, 0}, loop::defaultDock(), 70.0, 10.0);
  EXPECT_FALSE(r.contact);
  EXPECT_LT(r.max_pos_err_hold, 0.1);
  EXPECT_LT(r.max_head_err_hold_deg, 2.0);
  EXPECT_LT(r.max_speed_hold, 0.02);
  // The tighter goal of the project: 0.05 m, 1 deg, 0.01 m/s held for the last 10 s.
  EXPECT_LT(r.max_pos_err_hold, 0.05);
  EXPECT_LT(r.max_head_err_hold_deg, 1.0);
  EXPECT_LT(r.max_speed_hold, 0.01);
}

TEST(ClosedLoop, DocksFromBehindGoingAroundTheDock) {
  const auto cfg = loop::loadConfig(defaultConfigFile(Profile::kBerth), {"mppi.threads=2"});
  const auto r = loop::runClosedLoop(cfg, {15.0, -5.0, M_PI, 0, 0, 0}, loop::defaultDock(), 140.0, 10.0);
  EXPECT_FALSE(r.contact);
  EXPECT_LT(r.max_pos_err_hold, 0.05);
  EXPECT_LT(r.max_head_err_hold_deg, 1.0);
  EXPECT_LT(r.max_speed_hold, 0.01);
}

TEST(ContactCheck, DetectsOverlap) {
  const Footprint fp;
  const auto walls = loop::defaultDock().walls;
  EXPECT_FALSE(loop::hullTouchesWalls({10.0, -5.0, 0.0}, fp, walls));
  EXPECT_TRUE(loop::hullTouchesWalls({10.0, -3.7, 0.0}, fp, walls));   // beam 0.5 + 0.05 > 0.45
  EXPECT_TRUE(loop::hullTouchesWalls({11.3, -5.0, 0.0}, fp, walls));   // bow into the back wall
  EXPECT_FALSE(loop::hullTouchesWalls({7.0, -3.25, 0.0}, fp, walls));  // bow 0.25 m short of a wall tip
  EXPECT_TRUE(loop::hullTouchesWalls({7.3, -3.25, 0.0}, fp, walls));
}
