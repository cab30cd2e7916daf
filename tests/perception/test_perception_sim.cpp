// The detector and tracker on the simulator's LiDAR (3600 rays, sigma 0.1 m), seeded.
#include "berth/perception/tracker.hpp"
#include "berth/testing/scenes.hpp"
#include "sim_scan.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace berth::perception {
namespace {

using test::SimScan;

double centreError(const DockMeasurement& m, const DockSpec& d) { return (m.dock.position() - d.pose.position()).norm(); }
double headingErrorDeg(const DockMeasurement& m, const DockSpec& d) {
  return std::abs(radToDeg(wrapAngle(m.dock.psi - d.pose.psi)));
}

TEST(PerceptionSim, FrontSideBehindAndClutter) {
  SimScan s;
  Rng rng(3, rng_stream::kLidar);
  DockDetector det;
  for (const testing::Scene& w : {testing::Scene::preset("paper"), testing::Scene::preset("clutter")}) {
    const auto& dock = w.targetDock();
    for (const Pose2& p : {Pose2{5.0, -5.0, 0.0}, Pose2{7.0, -6.5, 0.5}, Pose2{-8.0, -4.0, 0.1}}) {
      const auto m = det.detect(s.take(w, p, rng), p);
      EXPECT_TRUE(m.detected) << p.x << ", " << p.y;
      EXPECT_LT(centreError(m, dock), 0.03);
      EXPECT_LT(headingErrorDeg(m, dock), 0.5);
    }
    const Pose2 behind{15.5, -8.0, 2.5};  // back wall + south wall from outside
    const auto m = det.detect(s.take(w, behind, rng), behind);
    EXPECT_TRUE(m.detected);
    EXPECT_LT(centreError(m, dock), 0.10);
    EXPECT_LT(headingErrorDeg(m, dock), 2.0);
    const Pose2 side{10.0, 0.0, -1.0};  // only the north wall: no confident wrong answer
    const auto ms = det.detect(s.take(w, side, rng), side);
    EXPECT_TRUE(!ms.detected || (centreError(ms, dock) < 0.3 && headingErrorDeg(ms, dock) < 5.0));
  }
}

TEST(PerceptionSim, TrackerHoldsTheDockWhenItHides) {
  SimScan s;
  Rng rng(5, rng_stream::kLidar);
  const testing::Scene w = testing::Scene::preset("paper");
  DockPerception perc;
  double t = 0.0;
  for (int i = 0; i < 5; ++i, t += 0.2) perc.process(t, s.take(w, {5.0, -5.0, 0.0}, rng), {5.0, -5.0, 0.0});
  // Beside the dock only its north wall shows: the estimate stays, aging.
  DockEstimate e;
  for (int i = 0; i < 5; ++i, t += 0.2) e = perc.process(t, s.take(w, {10.0, 0.5, 0.0}, rng), {10.0, 0.5, 0.0});
  EXPECT_TRUE(e.detected);
  EXPECT_LT((e.dock.position() - w.targetDock().pose.position()).norm(), 0.03);
  EXPECT_GT(e.age, 0.0);
  EXPECT_GT(e.walls[0].clearance, 2.0);
}

}  // namespace
}  // namespace berth::perception
