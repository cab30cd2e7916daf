// The size search (template.estimate_size; issue #14, berths of any size): slips of other sizes
// than the template's, seen by the simulator's LiDAR (3600 rays, sigma 0.1 m), measured to a few
// centimetres; a view that cannot tell the length does not claim it; the tracker starts from a
// view that measured the size and draws the walls at it.
#include "berth/perception/detector_stages.hpp"
#include "berth/perception/tracker.hpp"
#include "berth/testing/scenes.hpp"
#include "sim_scan.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace berth::perception {
namespace {

using test::SimScan;

DockSpec slipOf(double length, double width) {
  DockSpec d;
  d.side_length = length;
  d.half_width = 0.5 * width;
  d.back_offset = 0.5 * length;
  d.entry_distance = 0.5 * length;
  return d;
}

DetectorConfig sizeSearch() {
  DetectorConfig c;
  c.estimate_size = true;
  return c;
}

struct Slip {
  double length, width;
};
constexpr Slip kSlips[] = {{3.0, 2.4}, {4.0, 3.5}, {6.0, 4.0}};

// In front, off-axis, at the entrance, and across the open face from the north: the whole U in view.
const Pose2 kViews[] = {{5.0, -5.0, 0.0}, {7.0, -6.5, 0.5}, {9.0, -5.0, 0.0}, {4.8, -1.3, -0.7}};

TEST(SizeSearch, MeasuresSlipsOfOtherSizesToAFewCentimetres) {
  SimScan s;
  Rng rng(3, rng_stream::kLidar);
  DockDetector det(sizeSearch());
  for (const Slip& slip : kSlips) {
    const DockSpec truth = slipOf(slip.length, slip.width);
    const testing::Scene w = testing::Scene::slip(truth);
    int measured = 0;
    for (const Pose2& p : kViews) {
      const DockMeasurement m = det.detect(s.take(w, p, rng), p);
      ASSERT_TRUE(m.detected) << slip.length << " x " << slip.width << " from " << p.x << ", " << p.y;
      // Across the berth and in heading always; along it only where the length was measured.
      EXPECT_NEAR(m.dock.y, truth.pose.y, 0.04) << slip.length << " from " << p.x;
      EXPECT_LT(std::abs(radToDeg(wrapAngle(m.dock.psi - truth.pose.psi))), 1.0) << slip.length << " from " << p.x;
      EXPECT_NEAR(2.0 * m.tpl.half_width, slip.width, 0.04) << slip.length << " from " << p.x;
      if (!m.size_measured) continue;
      ++measured;
      EXPECT_LT((m.dock.position() - truth.pose.position()).norm(), 0.04) << slip.length << " from " << p.x;
      EXPECT_NEAR(m.tpl.side_length, slip.length, 0.05) << slip.length << " from " << p.x;
      // The entry point keeps the template's stand-off from the open face (here: on it).
      EXPECT_LT((m.entry - Vec2(10.0 - 0.5 * slip.length, -5.0)).norm(), 0.06) << slip.length << " from " << p.x;
    }
    EXPECT_GE(measured, 3) << slip.length << " x " << slip.width;
  }
}

TEST(SizeSearch, WithoutTheSearchAnotherSizeIsMissedOrMisplaced) {
  // The check above can fail: the fixed template does not fit a 3 m x 2.4 m slip.
  SimScan s;
  Rng rng(3, rng_stream::kLidar);
  DockDetector det;  // template.estimate_size off: the paper's 4 m x 3.5 m
  const DockSpec truth = slipOf(3.0, 2.4);
  const testing::Scene w = testing::Scene::slip(truth);
  int right = 0;
  for (const Pose2& p : kViews) {
    const DockMeasurement m = det.detect(s.take(w, p, rng), p);
    right += m.detected && (m.dock.position() - truth.pose.position()).norm() < 0.04;
  }
  EXPECT_LE(right, 1);
}

TEST(SizeSearch, AViewThatHidesTheBackClaimsNoLength) {
  // From the north-west the 6 m side wall hides the back wall: width yes, length no.
  SimScan s;
  Rng rng(4, rng_stream::kLidar);
  DockDetector det(sizeSearch());
  const testing::Scene w = testing::Scene::slip(slipOf(6.0, 4.0));
  const Pose2 p{5.5, -2.0, -0.7};
  const DockMeasurement m = det.detect(s.take(w, p, rng), p);
  EXPECT_FALSE(m.size_measured);
}

TEST(SizeSearch, OpenEndsComeFromTheRaysNotTheNoisyPoints) {
  // Range noise scatters returns past a wall's open end along a grazing ray; the end from the
  // rays' crossings stays within 2 cm where the points' extent overshoots.
  SimScan s;
  Rng rng(5, rng_stream::kLidar);
  DetectorConfig cfg = sizeSearch();
  const DockSpec truth = slipOf(3.0, 2.4);
  const testing::Scene w = testing::Scene::slip(truth);
  const Pose2 vessel{5.0, -5.0, 0.0};
  const ScanView scan = s.take(w, vessel, rng);
  ScanPoints points;
  scanToPoints(scan, cfg.mount, cfg.max_range, points);
  ScoringBuffers buffers;
  const ScoringScan view = scoringScan(scan, points, cfg, buffers);
  // The slip at its true pose (vessel frame) but 0.4 m too long: the ends and the back fix it.
  const Pose2 dock = vessel.inverse().compose(Pose2{9.8, -5.0, 0.0});  // its back wall where the slip's is
  DockTemplate tpl = resized(cfg.dock, 1.2, 3.4);
  const auto l = openEndLength(view, dock, tpl);
  ASSERT_TRUE(l.has_value());
  EXPECT_NEAR(l->tpl.side_length, 3.0, 0.02);
  EXPECT_LT((vessel.compose(l->pose).position() - truth.pose.position()).norm(), 0.02);
}

TEST(SizeSearch, TheTrackerStartsFromAMeasuredSizeAndDrawsTheWallsAtIt) {
  SimScan s;
  Rng rng(6, rng_stream::kLidar);
  const DockSpec truth = slipOf(3.0, 2.4);
  const testing::Scene w = testing::Scene::slip(truth);
  DockPerception perc(sizeSearch());
  DockEstimate e;
  double t = 0.0;
  for (int i = 0; i < 10; ++i, t += 0.2) e = perc.process(t, s.take(w, {5.0, -5.0, 0.0}, rng), {5.0, -5.0, 0.0});
  ASSERT_TRUE(e.detected);
  EXPECT_NEAR(e.tpl.side_length, 3.0, 0.03);
  EXPECT_NEAR(2.0 * e.tpl.half_width, 2.4, 0.03);
  // The back wall drawn where the slip's is (x = 11.5), 2.4 m + t long.
  const Segment& back = e.walls[static_cast<std::size_t>(WallRole::Back)].segment;
  EXPECT_NEAR(0.5 * (back.a.x() + back.b.x()), 11.5, 0.03);
  EXPECT_NEAR(back.length(), 2.4 + 0.1, 0.04);
  // Two walls alone (from behind) start no track of a slip of unknown size.
  DockPerception fresh(sizeSearch());
  const DockEstimate f = fresh.process(0.0, s.take(w, {16.0, -8.0, 2.5}, rng), {16.0, -8.0, 2.5});
  EXPECT_FALSE(f.detected);
}

}  // namespace
}  // namespace berth::perception
