// Each stage of DockDetector::detect (detector_stages.hpp) alone, on small synthetic inputs.
#include "berth/perception/detector_stages.hpp"

#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <numbers>
#include <random>

namespace berth::perception {
namespace {

using test::addSegmentPoints;
using test::kPi;

/// n points evenly along [a, b] (no noise), all labelled `label`.
void addCluster(std::vector<Vec2>& pts, std::vector<int>& labels, const Vec2& a, const Vec2& b, int n, int label) {
  for (int i = 0; i < n; ++i) {
    pts.push_back(a + (i + 0.5) / n * (b - a));
    labels.push_back(label);
  }
}

FoundWall wallAlong(const Vec2& a, const Vec2& b, int count = 40) {
  return {Line2::throughPoint(a, b - a), a, b, count};
}

void expectPoseNear(const Pose2& got, const Pose2& want, double tol_xy, double tol_psi) {
  EXPECT_NEAR(got.x, want.x, tol_xy);
  EXPECT_NEAR(got.y, want.y, tol_xy);
  EXPECT_NEAR(wrapAngle(got.psi - want.psi), 0.0, tol_psi);
}

TEST(StridedSubset, EvenStrideOrAllWhenFew) {
  std::vector<Vec2> v;
  for (int i = 0; i < 10; ++i) v.push_back({i, 0});
  std::vector<Vec2> out;
  stridedSubset(v, 4, out);  // step 2.5: indices 0, 2, 5, 7
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[1].x(), 2.0);
  EXPECT_EQ(out[2].x(), 5.0);
  EXPECT_EQ(out[3].x(), 7.0);
  stridedSubset(v, 10, out);
  EXPECT_EQ(out.size(), 10u);
}

TEST(CandidateGroups, DockSizedClustersAloneThenMergedAcrossSmallGaps) {
  std::vector<Vec2> pts;
  Clustering cl;
  addCluster(pts, cl.labels, {0, 0}, {2, 0}, 25, 0);
  addCluster(pts, cl.labels, {2.5, 0}, {4, 0}, 25, 1);    // 0.5 m from cluster 0
  addCluster(pts, cl.labels, {0, 5}, {1, 5}, 5, 2);       // too few points
  addCluster(pts, cl.labels, {0, 10}, {20, 10}, 30, 3);   // longer than a dock
  addCluster(pts, cl.labels, {30, 0}, {31, 0}, 25, 4);    // dock-sized but far from the others
  pts.push_back({50, 50});
  cl.labels.push_back(kNoise);
  cl.num_clusters = 5;
  const auto groups = candidateGroups(pts, cl, DetectorConfig{});
  ASSERT_EQ(groups.size(), 4u);
  EXPECT_EQ(groups[0], ClusterGroup{0});
  EXPECT_EQ(groups[1], ClusterGroup{1});
  EXPECT_EQ(groups[2], ClusterGroup{4});
  EXPECT_EQ(groups[3], (ClusterGroup{0, 1}));
  DetectorConfig tight;
  tight.merge_gap = 0.4;
  EXPECT_EQ(candidateGroups(pts, cl, tight).size(), 3u);  // no merge
}

TEST(GroupPoints, ThePointsOfTheGroupsClustersInOrder) {
  const std::vector<Vec2> pts{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  const std::vector<int> labels{1, kNoise, 2, 1};
  std::vector<Vec2> out{{9, 9}};
  groupPoints(pts, labels, {1}, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].x(), 0.0);
  EXPECT_EQ(out[1].x(), 3.0);
  groupPoints(pts, labels, {2, 1}, out);
  EXPECT_EQ(out.size(), 3u);
}

TEST(IsStraightQuay, LongThinLineYesDockOrShortLineNo) {
  const DockTemplate tpl;
  std::mt19937_64 gen(1);
  std::vector<Vec2> quay, wall, dock;
  addSegmentPoints(quay, {{0, 0}, {12, 0}}, 120, 0.03, gen);
  addSegmentPoints(wall, {{0, 0}, {4, 0}}, 60, 0.03, gen);
  for (const Segment& s : tpl.walls(Pose2{6, 0, 0.3})) addSegmentPoints(dock, s, 40, 0.03, gen);
  EXPECT_TRUE(isStraightQuay(quay, tpl));
  EXPECT_FALSE(isStraightQuay(wall, tpl));
  EXPECT_FALSE(isStraightQuay(dock, tpl));
}

TEST(MeasureWall, LongestRunWithoutAMetreGap) {
  std::vector<Vec2> group;
  for (int i = 0; i <= 30; ++i) group.push_back({0.1 * i, 1.0});      // x in [0, 3]
  for (int i = 0; i <= 5; ++i) group.push_back({5.0 + 0.1 * i, 1.0});  // after a 2 m gap
  group.push_back({1.0, 3.0});                                         // off the line
  const DetectorConfig cfg;
  WallScratch scratch;
  const FoundWall fw = measureWall(Line2::throughPoint({0, 1}, {1, 0}), group, cfg, scratch);
  EXPECT_EQ(scratch.inliers.size(), 37u);
  EXPECT_EQ(fw.count, 31);
  EXPECT_NEAR(std::min(fw.a.x(), fw.b.x()), 0.0, 1e-12);
  EXPECT_NEAR(std::max(fw.a.x(), fw.b.x()), 3.0, 1e-12);
  EXPECT_NEAR(fw.a.y(), 1.0, 1e-12);
  // Too few inliers: not a wall.
  const FoundWall none = measureWall(Line2::throughPoint({0, 3}, {1, 0}), group, cfg, scratch);
  EXPECT_EQ(none.count, 0);
}

TEST(FindWalls, TheThreeWallsOfAU) {
  const DockTemplate tpl;
  const Pose2 dock{6.0, 1.0, 0.4};
  std::mt19937_64 gen(2);
  std::vector<Vec2> group;
  const auto truth = tpl.walls(dock);
  for (const Segment& s : truth) addSegmentPoints(group, s, 60, 0.02, gen);
  WallScratch scratch;
  const auto walls = findWalls(group, DetectorConfig{}, scratch);
  ASSERT_EQ(walls.size(), 3u);
  for (const Segment& s : truth) {
    int matched = 0;
    for (const FoundWall& fw : walls) {
      if (std::abs(fw.line.signedDistance(s.a)) < 0.05 && std::abs(fw.line.signedDistance(s.b)) < 0.05) {
        ++matched;
        EXPECT_NEAR(fw.length(), (s.b - s.a).norm(), 0.25);
      }
    }
    EXPECT_EQ(matched, 1);
  }
}

TEST(FindWalls, TooFewDistinctPointsGiveNone) {
  const std::vector<Vec2> group(40, Vec2{1.0, 1.0});
  WallScratch scratch;
  EXPECT_TRUE(findWalls(group, DetectorConfig{}, scratch).empty());
}

TEST(PoseHypotheses, SideWallPairGivesTheAxisBothWays) {
  const DetectorConfig cfg;
  const auto hyps = poseHypotheses({wallAlong({4, 1.75}, {8, 1.75}), wallAlong({8, -1.75}, {4, -1.75})}, cfg);
  ASSERT_EQ(hyps.size(), 2u);
  EXPECT_NEAR(hyps[0].x, 6.0, 1e-9);
  EXPECT_NEAR(hyps[0].y, 0.0, 1e-9);
  EXPECT_NEAR(std::abs(wrapAngle(hyps[0].psi - hyps[1].psi)), kPi, 1e-9);
  // 1 m too wide for the berth: no pair, so every role of the first wall (4 m: back or side).
  const auto wide = poseHypotheses({wallAlong({4, 2.25}, {8, 2.25}), wallAlong({8, -2.25}, {4, -2.25})}, cfg);
  ASSERT_EQ(wide.size(), 6u);
  EXPECT_NEAR(wide[0].y, 2.25 - cfg.dock.back_offset, 1e-9);  // as the back wall, centre b from it
}

TEST(PoseHypotheses, CornerGivesEitherArmAsTheBackWall) {
  const DetectorConfig cfg;
  const auto hyps = poseHypotheses({wallAlong({8, -1.8}, {8, 1.8}), wallAlong({4, 1.75}, {8, 1.75})}, cfg);
  ASSERT_EQ(hyps.size(), 2u);
  expectPoseNear(hyps[0], Pose2{6.0, 0.0, 0.0}, 1e-9, 1e-9);  // the x = 8 wall as the back wall
  // A side wall too long for the back: only the one role.
  EXPECT_EQ(poseHypotheses({wallAlong({8, -1.8}, {8, 1.8}), wallAlong({3.5, 1.75}, {8, 1.75})}, cfg).size(), 1u);
}

TEST(PoseHypotheses, LoneWallPlaysEveryRoleOfTheFirstWallThatCan) {
  const DetectorConfig cfg;
  const FoundWall back_sized = wallAlong({8, -1.8}, {8, 1.8});
  EXPECT_EQ(poseHypotheses({back_sized}, cfg).size(), 6u);  // back wall both ways + 4 side roles
  EXPECT_TRUE(poseHypotheses({wallAlong({0, 0}, {6, 0})}, cfg).empty());  // too long for any role
  // Two walls at 45° (no pair): the first that can play a role gives them all.
  const auto hyps = poseHypotheses({wallAlong({0, 0}, {6, 0}), wallAlong({8, 1}, {10, 3})}, cfg);
  EXPECT_EQ(hyps.size(), 6u);
}

TEST(DistinctPoses, DropsNearDuplicatesOfEarlierPoses) {
  const auto out = distinctPoses({{0, 0, 0}, {0.2, 0, 0.05}, {0, 0, kPi}, {1, 0, 0}, {0, 0.1, -0.1}});
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].x, 0.0);
  EXPECT_EQ(out[1].psi, kPi);
  EXPECT_EQ(out[2].x, 1.0);
}

/// The paper's front view: vessel at (6, -5, 0), dock at (10, -5, 0): the dock 4 m ahead.
struct FrontView {
  DetectorConfig cfg;
  test::SyntheticScan synthetic = test::castScan(test::dockBoxes(DockTemplate{}, {10.0, -5.0, 0.0}), {6.0, -5.0, 0.0},
                                                 0.01, 4);
  ScanView scan = synthetic.view();
  ScanPoints points;
  ScoringBuffers buffers;
  Pose2 truth{4.0, 0.0, 0.0};
  ScoringScan scoring() {
    scanToPoints(scan, cfg.mount, cfg.max_range, points);
    return scoringScan(scan, points, cfg, buffers);
  }
};

TEST(ScoringScan, WeightsAreMetresOfWallAndRaysAreCached) {
  FrontView v;
  const ScoringScan s = v.scoring();
  EXPECT_TRUE(s.is360);
  EXPECT_EQ(s.full, 3600);
  ASSERT_EQ(s.weight.size(), v.points.size());
  EXPECT_NEAR(s.weight[0], v.points.xy[0].norm() * 2.0 * kPi / 3600.0, 1e-12);
  ASSERT_EQ(s.ray_dir.size(), 3600u);
  EXPECT_NEAR(s.ray_dir[0].x(), -1.0, 1e-12);  // angle_min = -pi
  const Vec2* cached = v.buffers.ray_dir.data();
  v.scoring();
  EXPECT_EQ(v.buffers.ray_dir.data(), cached);  // same geometry: not rebuilt
}

TEST(ScoreHypothesis, TruePoseBeatsShiftedAndFlippedOnes) {
  FrontView v;
  const ScoringScan s = v.scoring();
  const HypothesisScore at_truth = scoreHypothesis(s, v.truth, false);
  const HypothesisScore shifted = scoreHypothesis(s, {4.5, 0.3, 0.0}, false);
  const HypothesisScore flipped = scoreHypothesis(s, {4.0, 0.0, kPi}, false);
  EXPECT_GT(at_truth.value, shifted.value);
  EXPECT_GT(at_truth.value, flipped.value);
  EXPECT_EQ(at_truth.violations, 0);
  EXPECT_GT(flipped.violations, 10);  // the flipped back wall lies across the open face's rays
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GE(at_truth.wall_points[k], 15) << k;
    EXPECT_GT(at_truth.expected_points[k], 0) << k;
  }
  EXPECT_NEAR(at_truth.wall_extent[2], 3.5, 0.3);  // the back wall's inner face, seen whole
}

TEST(GatherFitPoints, ThePointsWithinTheGate) {
  FrontView v;
  const ScoringScan s = v.scoring();
  std::vector<Vec2> got;
  gatherFitPoints(s, v.truth, got);
  const HypothesisScore sc = scoreHypothesis(s, v.truth, false);
  EXPECT_GE(static_cast<int>(got.size()), sc.inliers);
  for (const Vec2& p : got) {
    EXPECT_LT(std::abs(templateResidual(v.cfg.dock, v.truth.toLocal(p), v.truth.toLocal(s.sensor))), v.cfg.fit_gate);
  }
}

TEST(RankHypotheses, BestFirst) {
  FrontView v;
  const ScoringScan s = v.scoring();
  const auto ranked = rankHypotheses(s, {{4.5, 0.3, 0.0}, {4.0, 0.0, kPi}, v.truth});
  ASSERT_EQ(ranked.size(), 3u);
  EXPECT_EQ(ranked[0].pose.x, v.truth.x);
  EXPECT_GE(ranked[0].score.value, ranked[1].score.value);
  EXPECT_GE(ranked[1].score.value, ranked[2].score.value);
}

TEST(RefineHypotheses, ConvergesFromAnOffsetStartAndPolishes) {
  FrontView v;
  const ScoringScan s = v.scoring();
  FitScratch scratch;
  const auto refined = refineHypotheses(s, rankHypotheses(s, {{4.25, 0.15, 0.04}}), scratch);
  ASSERT_EQ(refined.size(), 1u);
  expectPoseNear(refined[0].pose, v.truth, 0.05, degToRad(1.0));
  const RefinedPose best = polishBest(s, refined[0], scratch);
  expectPoseNear(best.pose, v.truth, 0.02, degToRad(0.5));
  EXPECT_LT(best.fit.rms, 0.05);
  EXPECT_EQ(Eigen::LLT<Eigen::Matrix3d>(best.fit.covariance).info(), Eigen::Success);
  // A hypothesis with too few inliers is not refined.
  EXPECT_TRUE(refineHypotheses(s, rankHypotheses(s, {{-20.0, 0.0, 0.0}}), scratch).empty());
}

RefinedPose seenWalls(std::array<int, 3> points) {
  RefinedPose r;
  r.fit.rms = 0.05;
  r.score.value = 10.0;
  r.score.predicted = 100;
  r.score.wall_points = points;
  r.score.wall_extent = {2.0, 2.0, 2.0};
  return r;
}

TEST(Decide, WallsSeenQualityAndAmbiguity) {
  const DetectorConfig cfg;
  const Decision all = decide(seenWalls({20, 20, 20}), std::nullopt, cfg);
  EXPECT_EQ(all.visible_walls, 3);
  EXPECT_DOUBLE_EQ(all.quality, 1.0);
  EXPECT_TRUE(all.detected);
  // A runner-up 5 % below: ambiguity (10 - 9.5) / (0.15 * 10) = 1/3.
  EXPECT_NEAR(decide(seenWalls({20, 20, 20}), 9.5, cfg).quality, 1.0 / 3.0, 1e-12);
  EXPECT_FALSE(decide(seenWalls({20, 20, 20}), 9.9, cfg).detected);
  const Decision one = decide(seenWalls({20, 3, 3}), std::nullopt, cfg);
  EXPECT_EQ(one.visible_walls, 1);
  EXPECT_EQ(one.wall_visible, (std::array<bool, 3>{true, false, false}));
  EXPECT_DOUBLE_EQ(one.quality, 0.25);
  EXPECT_FALSE(one.detected);
  // A wall the template says is clearly in view but that gave nothing halves the quality.
  RefinedPose missing = seenWalls({20, 20, 0});
  missing.score.expected_strong[2] = 30;
  EXPECT_DOUBLE_EQ(decide(missing, std::nullopt, cfg).quality, 0.4);
  // Free-space violations: 1 - 4 * 10 / 100.
  RefinedPose violated = seenWalls({20, 20, 20});
  violated.score.violations = 10;
  EXPECT_NEAR(decide(violated, std::nullopt, cfg).quality, 0.6, 1e-12);
}

TEST(FillMeasurement, WorldFrameAndWalls) {
  const DetectorConfig cfg;
  RefinedPose best = seenWalls({20, 20, 7});
  best.pose = {4.0, 0.0, 0.0};
  best.score.inliers = 47;
  best.fit.covariance = Eigen::Vector3d(1e-4, 4e-4, 1e-5).asDiagonal();
  Decision d;
  d.wall_visible = {true, true, false};
  d.visible_walls = 2;
  d.quality = 0.7;
  d.detected = true;
  DockMeasurement m;
  fillMeasurement(best, d, Pose2{6.0, -5.0, kPi / 2}, cfg, m);
  expectPoseNear(m.dock, Pose2{6.0, -1.0, kPi / 2}, 1e-12, 1e-12);
  EXPECT_NEAR(m.covariance(0, 0), 4e-4, 1e-15);  // x and y swap under a quarter turn
  EXPECT_NEAR(m.covariance(1, 1), 1e-4, 1e-15);
  EXPECT_NEAR((m.entry - Vec2(6.0, -3.0)).norm(), 0.0, 1e-12);  // 2 m before the centre
  EXPECT_EQ(m.walls[2].num_points, 7);
  EXPECT_FALSE(m.walls[2].visible);
  EXPECT_EQ(m.num_points, 47);
  EXPECT_EQ(m.visible_walls, 2);
  EXPECT_TRUE(m.detected);
  EXPECT_GT(m.min_clearance, 0.0);
}

}  // namespace
}  // namespace berth::perception
