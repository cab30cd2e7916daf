// DockTracker: fusion, hidden dock, outlier gate, restart on consistent disagreement.
#include "berth/perception/tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace berth::perception {
namespace {

DockMeasurement meas(double x, double y, double psi, double sigma = 0.02) {
  DockMeasurement m;
  m.detected = true;
  m.dock = {x, y, psi};
  m.quality = 0.9;
  m.visible_walls = 3;
  m.num_points = 500;
  m.covariance = Eigen::Vector3d(sigma * sigma, sigma * sigma, 1e-4).asDiagonal();
  return m;
}

TEST(DockTracker, InitialisesAndFuses) {
  DockTracker t(TrackerConfig{}, DockTemplate{});
  const Pose2 vessel{6.0, -5.0, 0.0};
  auto e = t.update(0.0, std::nullopt, vessel);
  EXPECT_FALSE(e.detected);
  e = t.update(0.2, meas(10.02, -5.0, 0.0), vessel);
  EXPECT_TRUE(e.detected);
  EXPECT_TRUE(e.measured);
  const double var0 = e.covariance(0, 0);
  e = t.update(0.4, meas(9.98, -5.0, 0.0), vessel);
  EXPECT_TRUE(e.measured);
  EXPECT_NEAR(e.dock.x, 10.0, 0.005);
  EXPECT_LT(e.covariance(0, 0), var0);
  EXPECT_NEAR(e.entry.x(), 8.0, 0.01);
  EXPECT_DOUBLE_EQ(e.age, 0.0);
}

TEST(DockTracker, KeepsTheEstimateWhileHidden) {
  DockTracker t(TrackerConfig{}, DockTemplate{});
  t.update(0.0, meas(10.0, -5.0, 0.0), {6.0, -5.0, 0.0});
  DockMeasurement none;  // not detected
  auto e = t.update(1.0, none, {15.0, -5.0, 3.0});
  e = t.update(3.0, std::nullopt, {15.5, -5.0, std::numbers::pi});
  EXPECT_TRUE(e.detected);
  EXPECT_FALSE(e.measured);
  EXPECT_NEAR(e.dock.x, 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(e.age, 3.0);
  // Clearances follow the current vessel pose: the back wall (x = 12) is ~2.75 m from its hull.
  EXPECT_NEAR(e.walls[2].clearance, 15.5 - 0.75 - 12.05, 0.05);
  EXPECT_GT(e.covariance(0, 0), 0.02 * 0.02);  // process noise grew it
}

TEST(DockTracker, RejectsAnOutlierThenRestartsOnConsistentOnes) {
  TrackerConfig cfg;
  cfg.reinit_after_rejections = 3;
  cfg.reinit_min_s = 0.0;  // the count alone (the time span: below)
  DockTracker t(cfg, DockTemplate{});
  const Pose2 v{6.0, -5.0, 0.0};
  t.update(0.0, meas(10.0, -5.0, 0.0), v);
  t.update(0.2, meas(10.0, -5.0, 0.0), v);
  auto e = t.update(0.4, meas(11.0, -5.0, 0.0), v);  // 1 m off with 2 cm sigma
  EXPECT_TRUE(e.rejected);
  EXPECT_FALSE(e.measured);
  EXPECT_NEAR(e.dock.x, 10.0, 1e-6);
  e = t.update(0.6, meas(11.0, -5.0, 0.0), v);
  EXPECT_TRUE(e.rejected);
  e = t.update(0.8, meas(11.0, -5.0, 0.0), v);  // third consistent rejection: the track was wrong
  EXPECT_TRUE(e.measured);
  EXPECT_NEAR(e.dock.x, 11.0, 1e-6);
}

// A jump of the navigation solution (multipath, 0.5 m for 2 s) moves every world-frame
// measurement consistently: the track must not follow it there and back, only a disagreement
// lasting reinit_min_s (3 s) restarts it.
TEST(DockTracker, ANavigationJumpShorterThanReinitMinSDoesNotMoveTheTrack) {
  DockTracker t(TrackerConfig{}, DockTemplate{});
  const Pose2 v{6.0, -5.0, 0.0};
  double t_s = 0.0;
  for (; t_s < 2.0; t_s += 0.1) t.update(t_s, meas(10.0, -5.0, 0.0), v);
  DockEstimate e;
  for (const double until = t_s + 2.0; t_s < until; t_s += 0.1) {  // 20 consistent rejections in 2 s
    e = t.update(t_s, meas(10.5, -5.0, 0.0), v);
    EXPECT_TRUE(e.rejected);
    EXPECT_NEAR(e.dock.x, 10.0, 1e-6);
  }
  e = t.update(t_s, meas(10.0, -5.0, 0.0), v);  // the jump is over
  EXPECT_TRUE(e.measured);
  for (const double until = t_s + 3.5; t_s < until; t_s += 0.1) e = t.update(t_s, meas(10.5, -5.0, 0.0), v);
  EXPECT_TRUE(e.measured);  // 3.5 s of it: the dock really is there
  EXPECT_NEAR(e.dock.x, 10.5, 0.02);
}

TEST(DockTracker, IgnoresLowQualityAndWrapsAngles) {
  DockTracker t(TrackerConfig{}, DockTemplate{});
  auto m = meas(0.0, 0.0, 3.13);
  t.update(0.0, m, Pose2{});
  m = meas(0.0, 0.0, -3.13);  // 0.02 rad across the wrap
  auto e = t.update(0.2, m, Pose2{});
  EXPECT_TRUE(e.measured);
  EXPECT_GT(std::abs(e.dock.psi), 3.1);
  auto low = meas(5.0, 5.0, 0.0);
  low.quality = 0.1;
  e = t.update(0.4, low, Pose2{});
  EXPECT_FALSE(e.measured);
  EXPECT_FALSE(e.rejected);
  EXPECT_NEAR(e.dock.x, 0.0, 1e-9);
}

// Found by the fuzzer: a NaN vessel pose made a "detected" dock at NaN. Non-finite input never
// reaches the filter, and the track survives it.
TEST(DockTracker, NonFiniteMeasurementsAndPosesAreNotUsed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  DockTracker t(TrackerConfig{}, DockTemplate{});
  const Pose2 vessel{6.0, -5.0, 0.0};
  auto e = t.update(0.0, meas(nan, -5.0, 0.0), vessel);
  EXPECT_FALSE(e.detected);
  auto bad_cov = meas(10.0, -5.0, 0.0);
  bad_cov.covariance(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(t.update(0.2, bad_cov, vessel).detected);
  e = t.update(0.4, meas(10.0, -5.0, 0.0), vessel);
  ASSERT_TRUE(e.detected);
  e = t.update(0.6, meas(10.0, nan, 0.0), vessel);
  EXPECT_TRUE(e.detected);
  EXPECT_FALSE(e.measured);
  EXPECT_NEAR(e.dock.x, 10.0, 1e-9);
  EXPECT_NEAR(e.dock.y, -5.0, 1e-9);

  DockPerception p;
  std::vector<float> ranges(720, 5.0f);
  const ScanView scan{-std::numbers::pi, 2 * std::numbers::pi / 720, 0.1, 50.0, ranges.data(), ranges.size()};
  for (const Pose2& pose : {Pose2{nan, 0.0, 0.0}, Pose2{0.0, 0.0, nan}, Pose2{0.0, std::numeric_limits<double>::infinity(), 0.0}}) {
    EXPECT_FALSE(p.process(0.0, scan, pose).detected);
    EXPECT_FALSE(p.lastMeasurement().detected);
  }
  EXPECT_FALSE(p.process(nan, scan, Pose2{}).detected);
}

// Navigation noise moves every world-frame measurement: position noise shifts the dock, heading
// noise swings it about the vessel (5 m away: 1 degree is 8.7 cm). With the detector's 1 cm
// covariance alone the gate rejects most such measurements (and the track lives on restarts);
// with the navigation's covariance added the tracker takes nearly all of them.
double acceptedFraction(bool with_nav) {
  DockTracker t(TrackerConfig{}, DockTemplate{});
  const NavigationUncertainty nav{0.05, 1.0 * std::numbers::pi / 180.0};
  std::mt19937 rng(4);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Pose2 vessel{5.0, -5.0, 0.0};
  int accepted = 0, n = 0;
  for (int i = 0; i < 400; ++i) {
    const double ex = nav.sigma_xy * n01(rng), ey = nav.sigma_xy * n01(rng), dpsi = nav.sigma_psi * n01(rng);
    // The true dock (10, -5, 0) seen from a pose off by (ex, ey, dpsi): rotated about the vessel.
    const double rx = 10.0 - vessel.x, ry = -5.0 - vessel.y;
    DockMeasurement m = meas(vessel.x + ex + std::cos(dpsi) * rx - std::sin(dpsi) * ry,
                             vessel.y + ey + std::sin(dpsi) * rx + std::cos(dpsi) * ry, dpsi, 0.01);
    if (with_nav) addNavigationCovariance(m, vessel, nav);
    const auto e = t.update(0.1 * i, m, vessel);
    if (i >= 20) {
      accepted += e.measured && !e.rejected;
      ++n;
    }
  }
  return double(accepted) / n;
}

TEST(DockPerception, NavigationCovarianceKeepsNoisyOdometryMeasurementsInTheGate) {
  EXPECT_GT(acceptedFraction(true), 0.97);
  EXPECT_LT(acceptedFraction(false), 0.5);
}

TEST(DockPerception, NavigationCovarianceHasTheLeverArmOfTheHeading) {
  DockMeasurement m = meas(10.0, -5.0, 0.0, 0.0);
  m.covariance.setZero();
  addNavigationCovariance(m, {6.0, -5.0, 0.3}, {0.02, 0.01});
  // The dock 4 m ahead along x: heading noise moves it along y by 4 * 0.01 m.
  EXPECT_NEAR(m.covariance(0, 0), 0.02 * 0.02, 1e-12);
  EXPECT_NEAR(m.covariance(1, 1), 0.02 * 0.02 + 0.04 * 0.04, 1e-12);
  EXPECT_NEAR(m.covariance(2, 2), 1e-4, 1e-12);
  EXPECT_NEAR(m.covariance(1, 2), 0.04 * 0.01, 1e-12);
  EXPECT_NEAR(m.covariance(0, 1), 0.0, 1e-12);
  DockMeasurement z = meas(10.0, -5.0, 0.0);
  const Eigen::Matrix3d before = z.covariance;
  addNavigationCovariance(z, {6.0, -5.0, 0.0}, {});
  EXPECT_EQ(z.covariance, before);  // none given: unchanged
}

}  // namespace
}  // namespace berth::perception
