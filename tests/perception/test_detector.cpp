// The detector end to end on synthetic scans: known dock poses, partial views, clutter, bad scans.
#include "berth/core/parameters.hpp"
#include "berth/perception/detector.hpp"

#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace berth::perception {
namespace {

using test::Box;
using test::castScan;
using test::dockBoxes;

using test::kPi;

const Pose2 kPaperDock{10.0, -5.0, 0.0};

DockMeasurement detectIn(const std::vector<Box>& boxes, const Pose2& vessel, std::uint64_t seed = 1,
                         double sigma = 0.1) {
  const auto scan = castScan(boxes, vessel, sigma, seed);
  DockDetector det;
  return det.detect(scan.view(), vessel);
}

void expectPose(const DockMeasurement& m, const Pose2& truth, double pos_tol, double deg_tol) {
  EXPECT_TRUE(m.detected) << "quality " << m.quality << " walls " << m.visible_walls;
  EXPECT_LT((m.dock.position() - truth.position()).norm(), pos_tol)
      << "got (" << m.dock.x << ", " << m.dock.y << ", " << radToDeg(m.dock.psi) << "°)";
  EXPECT_LT(std::abs(radToDeg(wrapAngle(m.dock.psi - truth.psi))), deg_tol) << "got " << radToDeg(m.dock.psi) << "°";
}

TEST(DockDetector, FrontViewOfThePaperDock) {
  const DockTemplate tpl;
  const auto m = detectIn(dockBoxes(tpl, kPaperDock), {6.0, -5.0, 0.2});
  expectPose(m, kPaperDock, 0.03, 0.5);
  EXPECT_EQ(m.visible_walls, 3);
  EXPECT_GT(m.quality, 0.7);
  EXPECT_NEAR(m.entry.x(), 8.0, 0.05);
  EXPECT_NEAR(m.entry.y(), -5.0, 0.05);
  EXPECT_EQ(m.walls[0].role, WallRole::Left);
  EXPECT_NEAR(m.walls[0].segment.midpoint().y(), -3.25, 0.05);  // left of a vessel heading +x: north
  EXPECT_NEAR(m.walls[2].segment.midpoint().x(), 12.0, 0.05);
  // Hull corners of a vessel at (6, -5): nearest wall is the side walls' open end, ~1.9 m away.
  EXPECT_GT(m.min_clearance, 1.0);
  EXPECT_LT(m.min_clearance, 2.5);
}

// Common 2D LiDARs: 1° (360 rays, 12 m), 0.5° and 0.25° rays. The point counts of the config are
// for the paper's 0.1° rays and are scaled to each scan's own resolution.
TEST(DockDetector, SparserLidarsSeeTheDock) {
  const DockTemplate tpl;
  for (const int rays : {360, 720, 1440}) {
    SCOPED_TRACE(std::to_string(rays) + " rays");
    const Pose2 vessel{6.0, -5.0, 0.2};
    const auto scan = castScan(dockBoxes(tpl, kPaperDock), vessel, 0.03, 1, rays, 12.0);
    DockDetector det;
    const auto m = det.detect(scan.view(), vessel);
    expectPose(m, kPaperDock, 0.05, 1.0);
    EXPECT_EQ(m.visible_walls, 3);
  }
}

// Without the scaling, a 1° LiDAR's walls have too few points for the 0.1° counts: nothing found.
TEST(DockDetector, UnscaledPointCountsMissTheDockInA1DegreeScan) {
  const Pose2 vessel{6.0, -5.0, 0.2};
  const auto scan = castScan(dockBoxes(DockTemplate{}, kPaperDock), vessel, 0.03, 1, 360, 12.0);
  DetectorConfig cfg;
  cfg.reference_resolution = 0.0;
  DockDetector det(cfg);
  EXPECT_FALSE(det.detect(scan.view(), vessel).detected);
}

TEST(DetectorConfig, PointCountsFollowTheScanResolution) {
  const DetectorConfig c;  // 10 / 20 / 15 points for 0.1° rays
  const double deg = std::numbers::pi / 180.0;
  const DetectorConfig paper = forScanResolution(c, static_cast<float>(2.0 * std::numbers::pi / 3600));
  EXPECT_EQ(paper.dbscan.min_points, c.dbscan.min_points);  // float rounding of 2 pi / 3600 included
  EXPECT_EQ(paper.min_cluster_points, c.min_cluster_points);
  EXPECT_EQ(paper.min_wall_points, c.min_wall_points);
  const DetectorConfig denser = forScanResolution(c, 0.05 * deg);
  EXPECT_EQ(denser.min_wall_points, c.min_wall_points);  // never scaled up
  const DetectorConfig quarter = forScanResolution(c, 0.25 * deg);
  EXPECT_EQ(quarter.dbscan.min_points, 4);
  EXPECT_EQ(quarter.min_cluster_points, 8);
  EXPECT_EQ(quarter.min_wall_points, 6);
  const DetectorConfig one = forScanResolution(c, -1.0 * deg);  // a clockwise scan: |increment|
  EXPECT_EQ(one.dbscan.min_points, 3);                          // the floors
  EXPECT_EQ(one.min_cluster_points, 8);
  EXPECT_EQ(one.min_wall_points, 5);
  DetectorConfig off = c;
  off.reference_resolution = 0.0;
  EXPECT_EQ(forScanResolution(off, 1.0 * deg).min_wall_points, c.min_wall_points);
}

TEST(DockDetector, NearVerticalWallsInTheVesselFrame) {
  // The slope form fails here: the dock's side walls run along y.
  const DockTemplate tpl;
  for (double psi : {kPi / 2, degToRad(95.0), -kPi / 2}) {
    const Pose2 dock{0.0, 8.0, psi};
    const Vec2 dir(std::cos(psi), std::sin(psi));
    const Vec2 from = dock.position() - 6.0 * dir;
    const auto m = detectIn(dockBoxes(tpl, dock), {from.x(), from.y(), psi});
    SCOPED_TRACE("psi " + std::to_string(radToDeg(psi)));
    expectPose(m, dock, 0.03, 0.5);
  }
}

TEST(DockDetector, OpenFaceDirectionIsResolved) {
  // A dock opening towards +x (berthed heading pi), seen from the open side and from behind.
  const DockTemplate tpl;
  const Pose2 dock{0.0, 0.0, kPi};
  expectPose(detectIn(dockBoxes(tpl, dock), {-6.0 * std::cos(kPi), 0.5, 0.0}), dock, 0.05, 1.0);
  const auto behind = detectIn(dockBoxes(tpl, dock), {-5.0, -3.5, 0.0});  // back wall + right wall outside
  expectPose(behind, dock, 0.10, 2.0);
}

TEST(DockDetector, TwoWallViewFromBehind) {
  const DockTemplate tpl;
  const auto m = detectIn(dockBoxes(tpl, kPaperDock), {15.5, -8.0, 2.0});
  expectPose(m, kPaperDock, 0.10, 2.0);
  EXPECT_EQ(m.visible_walls, 2);
  EXPECT_FALSE(m.walls[0].visible);  // the north wall hides behind the back wall
}

TEST(DockDetector, ClutterDoesNotPullTheEstimate) {
  const DockTemplate tpl;
  auto boxes = dockBoxes(tpl, kPaperDock);
  boxes.push_back({Segment{{-5.0, -9.5}, {25.0, -9.5}}, 0.3});  // a long quay wall south of the dock
  boxes.push_back({Segment{{3.0, -1.5}, {6.0, -1.0}}, 1.2});    // a moored boat
  for (const Pose2& v : {Pose2{6.0, -5.0, 0.0}, Pose2{4.5, -4.0, 0.3}, Pose2{0.0, -6.0, 0.0}}) {
    const auto m = detectIn(boxes, v);
    SCOPED_TRACE("vessel " + std::to_string(v.x) + ", " + std::to_string(v.y));
    expectPose(m, kPaperDock, 0.03, 0.5);
  }
}

TEST(DockDetector, OneWallViewIsNotAConfidentGuess) {
  const DockTemplate tpl;
  const auto walls = dockBoxes(tpl, kPaperDock);
  const auto m = detectIn({walls[0]}, {10.0, 0.0, 0.0});  // only the north wall exists
  EXPECT_FALSE(m.detected);
  EXPECT_LT(m.quality, 0.5);
}

TEST(DockDetector, EmptyAllInfAndNaNScans) {
  DockDetector det;
  EXPECT_FALSE(det.detect(ScanView{}, Pose2{}).detected);
  std::vector<float> r(3600, std::numeric_limits<float>::infinity());
  ScanView v{-kPi, 2 * kPi / 3600, 0.1, 50.0, r.data(), r.size()};
  auto m = det.detect(v, Pose2{});
  EXPECT_FALSE(m.detected);
  EXPECT_EQ(m.scan_points, 0);
  std::fill(r.begin(), r.end(), std::numeric_limits<float>::quiet_NaN());
  EXPECT_FALSE(det.detect(v, Pose2{}).detected);
  // NaNs sprinkled into a good scan are ignored.
  auto scan = castScan(dockBoxes(DockTemplate{}, kPaperDock), {6.0, -5.0, 0.0}, 0.1, 3);
  for (std::size_t i = 0; i < scan.ranges.size(); i += 7) scan.ranges[i] = std::numeric_limits<float>::quiet_NaN();
  m = det.detect(scan.view(), {6.0, -5.0, 0.0});
  expectPose(m, kPaperDock, 0.03, 0.5);
}


// A scan whose angles no real sensor sends (the CI fuzz run found a denormal angle_increment
// overflowing the ray-index arithmetic): rejected by name, never detected, and the detector
// still works on the next good scan.
TEST(DockDetector, ScansWithUnusableAngularGeometryAreRejected) {
  auto good = castScan(dockBoxes(DockTemplate{}, kPaperDock), {6.0, -5.0, 0.0}, 0.1, 3);
  ScanView v = good.view();
  ASSERT_FALSE(scanGeometryProblem(v).has_value());
  DockDetector det;
  const struct {
    double angle_min, angle_increment;
    const char* field;
  } bad[] = {
      {v.angle_min, 1e-300, "angle_increment"},
      {v.angle_min, -1e-9, "angle_increment"},
      {v.angle_min, 7.0, "angle_increment"},
      {v.angle_min, std::numeric_limits<double>::quiet_NaN(), "angle_increment"},
      {v.angle_min, std::numeric_limits<double>::infinity(), "angle_increment"},
      {1e300, v.angle_increment, "angle_min"},
      {std::numeric_limits<double>::quiet_NaN(), v.angle_increment, "angle_min"},
  };
  for (const auto& b : bad) {
    ScanView s = v;
    s.angle_min = b.angle_min;
    s.angle_increment = b.angle_increment;
    const auto problem = scanGeometryProblem(s);
    ASSERT_TRUE(problem.has_value()) << b.angle_min << " " << b.angle_increment;
    EXPECT_EQ(problem->rfind(b.field, 0), 0u) << *problem;
    EXPECT_NE(problem->find("expected"), std::string::npos) << *problem;
    EXPECT_FALSE(det.detect(s, {6.0, -5.0, 0.0}).detected) << *problem;
  }
  // A negative increment (a sensor sweeping clockwise) is a valid scan.
  ScanView cw = v;
  cw.angle_min = v.angle_min + static_cast<double>(v.count - 1) * v.angle_increment;
  cw.angle_increment = -v.angle_increment;
  EXPECT_FALSE(scanGeometryProblem(cw).has_value());
  expectPose(det.detect(v, {6.0, -5.0, 0.0}), kPaperDock, 0.03, 0.5);
}
TEST(DockDetector, VesselFrameWithoutPoseAndWorldFrameWithIt) {
  const DockTemplate tpl;
  const Pose2 vessel{6.0, -4.0, 0.4};
  const auto scan = castScan(dockBoxes(tpl, kPaperDock), vessel, 0.1, 9);
  DockDetector det;
  const auto local = det.detect(scan.view(), Pose2{});
  const auto world = det.detect(scan.view(), vessel);
  const Pose2 expect_local = vessel.inverse().compose(kPaperDock);
  expectPose(local, expect_local, 0.03, 0.5);
  expectPose(world, kPaperDock, 0.03, 0.5);
  // Deterministic: the same scan gives the same numbers.
  const auto again = det.detect(scan.view(), vessel);
  EXPECT_EQ(again.dock.x, world.dock.x);
  EXPECT_EQ(again.dock.psi, world.dock.psi);
}

TEST(DockDetector, CovarianceIsSmallAndPositive) {
  const auto m = detectIn(dockBoxes(DockTemplate{}, kPaperDock), {6.0, -5.0, 0.0});
  const Eigen::LLT<Eigen::Matrix3d> llt(m.covariance);  // positive definite
  EXPECT_EQ(llt.info(), Eigen::Success);
  EXPECT_LT(std::sqrt(m.covariance(0, 0)), 0.05);
  EXPECT_LT(std::sqrt(m.covariance(2, 2)), degToRad(1.0));
}

TEST(DetectorConfig, FromParameters) {
  params::Parameters p("berth_perception");
  p.loadString("berth_perception:\n  ros__parameters:\n    detector:\n      max_range: 30.0\n"
               "      dbscan: {eps: 0.4, search: kdtree}\n    template:\n      half_width: 2.0\n",
               "test.yaml");
  const DetectorConfig c = detectorConfigFromParameters(p);
  EXPECT_DOUBLE_EQ(c.max_range, 30.0);
  EXPECT_DOUBLE_EQ(c.dbscan.eps, 0.4);
  EXPECT_EQ(c.dbscan.search, NeighbourSearch::KdTree);
  EXPECT_DOUBLE_EQ(c.dock.half_width, 2.0);
  EXPECT_NO_THROW(p.finalize());

  params::Parameters bad("berth_perception");
  bad.setOverride("detector.dbscan.eps=-1");
  EXPECT_THROW(detectorConfigFromParameters(bad), params::ParameterError);
  params::Parameters typo("berth_perception");
  typo.setOverride("detector.dbscan.epsilon=0.5");
  detectorConfigFromParameters(typo);
  EXPECT_THROW(typo.finalize(), params::ParameterError);
}

TEST(DetectorConfig, ShippedFileLoads) {
  params::Parameters p("berth_perception");
  p.loadFile(std::string(BERTH_CONFIG_DIR) + "/berth_perception.yaml");
  const DetectorConfig c = detectorConfigFromParameters(p);
  EXPECT_NO_THROW(p.finalize());
  EXPECT_DOUBLE_EQ(c.dock.side_length, 4.0);
}

}  // namespace
}  // namespace berth::perception
