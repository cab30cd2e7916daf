// Each pipeline stage on synthetic points with known answers.
#include "berth/perception/clustering.hpp"
#include "berth/perception/dock_model.hpp"
#include "berth/perception/scan.hpp"
#include "berth/perception/wall_fit.hpp"

#include "synthetic.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>

namespace berth::perception {
namespace {

using test::addSegmentPoints;

TEST(ScanToPoints, ConvertsAndDropsInvalidReturns) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> r{1.0f, nan, inf, 0.05f, 45.0f, 2.0f, -inf};
  ScanView v{0.0, std::numbers::pi / 2, 0.1, 50.0, r.data(), r.size()};
  ScanPoints pts;
  scanToPoints(v, Pose2{}, 40.0, pts);
  ASSERT_EQ(pts.size(), 2u);  // NaN, +inf, < range_min, > max_range (40) and -inf dropped
  EXPECT_NEAR(pts.xy[0].x(), 1.0, 1e-9);
  EXPECT_NEAR(pts.xy[0].y(), 0.0, 1e-9);
  EXPECT_EQ(pts.ray[1], 5u);  // ray 5: angle 5 * 90° = 450° = 90°
  EXPECT_NEAR(pts.xy[1].x(), 0.0, 1e-9);
  EXPECT_NEAR(pts.xy[1].y(), 2.0, 1e-9);
}

TEST(ScanToPoints, AppliesTheMountPose) {
  const std::vector<float> r{1.0f};
  ScanView v{0.0, 0.1, 0.0, 50.0, r.data(), r.size()};
  ScanPoints pts;
  scanToPoints(v, Pose2{0.5, 0.2, std::numbers::pi / 2}, 40.0, pts);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_NEAR(pts.xy[0].x(), 0.5, 1e-9);
  EXPECT_NEAR(pts.xy[0].y(), 1.2, 1e-9);
}

TEST(ScanToPoints, EmptyAndNullScans) {
  ScanPoints pts;
  scanToPoints(ScanView{}, Pose2{}, 40.0, pts);
  EXPECT_EQ(pts.size(), 0u);
}

std::vector<Vec2> twoLinesAndNoise() {
  std::mt19937_64 gen(3);
  std::vector<Vec2> pts;
  addSegmentPoints(pts, {{0, 0}, {4, 0}}, 80, 0.03, gen);
  addSegmentPoints(pts, {{10, 5}, {10, 9}}, 80, 0.03, gen);
  pts.push_back({20, 20});
  pts.push_back({-5, 7});
  return pts;
}

TEST(Dbscan, SeparatesClustersAndNoise) {
  const auto pts = twoLinesAndNoise();
  const Clustering c = dbscan(pts, DbscanConfig{0.5, 10, NeighbourSearch::Grid});
  EXPECT_EQ(c.num_clusters, 2);
  EXPECT_EQ(c.labels[0], 0);
  EXPECT_EQ(c.labels[79], 0);
  EXPECT_EQ(c.labels[80], 1);
  EXPECT_EQ(c.labels[160], kNoise);
  EXPECT_EQ(c.labels[161], kNoise);
}

TEST(Dbscan, GridMatchesKdTree) {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-15.0, 15.0);
  std::vector<Vec2> pts;
  for (int i = 0; i < 600; ++i) pts.push_back({u(gen), u(gen)});
  addSegmentPoints(pts, {{-3, -3}, {3, 4}}, 300, 0.1, gen);
  for (double eps : {0.5, 1.2}) {
    const Clustering a = dbscan(pts, DbscanConfig{eps, 5, NeighbourSearch::Grid});
    const Clustering b = dbscan(pts, DbscanConfig{eps, 5, NeighbourSearch::KdTree});
    EXPECT_EQ(a.num_clusters, b.num_clusters) << "eps " << eps;
    std::size_t same = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) same += a.labels[i] == b.labels[i];
    // Only border points reachable from two clusters may differ.
    EXPECT_GE(same, pts.size() - 3) << "eps " << eps;
  }
}

TEST(Dbscan, MinPointsCountsThePointItself) {
  const std::vector<Vec2> pts{{0, 0}, {0.1, 0}, {0.2, 0}};
  EXPECT_EQ(dbscan(pts, DbscanConfig{0.5, 3, NeighbourSearch::Grid}).num_clusters, 1);
  EXPECT_EQ(dbscan(pts, DbscanConfig{0.5, 4, NeighbourSearch::Grid}).num_clusters, 0);
  EXPECT_EQ(dbscan(pts, DbscanConfig{0.5, 3, NeighbourSearch::KdTree}).num_clusters, 1);
  EXPECT_EQ(dbscan({}, DbscanConfig{}).num_clusters, 0);
}

TEST(Gmm, BicPicksThreeWallsOfAUAndTwoOfAnL) {
  const DockTemplate tpl;
  const auto walls = tpl.localWalls();
  std::mt19937_64 gen(5);
  std::vector<Vec2> u_pts, l_pts;
  for (const auto& w : walls) addSegmentPoints(u_pts, w, 120, 0.05, gen);
  addSegmentPoints(l_pts, walls[0], 120, 0.05, gen);
  addSegmentPoints(l_pts, walls[2], 120, 0.05, gen);
  const GaussianMixture gu = fitGmmBic(u_pts, 2, 3, GmmConfig{});
  EXPECT_EQ(gu.size(), 3);
  const GaussianMixture gl = fitGmmBic(l_pts, 2, 3, GmmConfig{});
  EXPECT_EQ(gl.size(), 2);
  // Each U component sits on one wall: its mean near a wall midpoint.
  for (const Vec2& m : gu.means) {
    double best = 1e9;
    for (const auto& w : walls) best = std::min(best, (m - w.midpoint()).norm());
    EXPECT_LT(best, 0.3);
  }
}

TEST(Gmm, DeterministicForASeed) {
  std::mt19937_64 gen(8);
  std::vector<Vec2> pts;
  addSegmentPoints(pts, {{0, 0}, {3, 0}}, 100, 0.05, gen);
  addSegmentPoints(pts, {{0, 2}, {3, 2}}, 100, 0.05, gen);
  const auto a = fitGmm(pts, 2, GmmConfig{});
  const auto b = fitGmm(pts, 2, GmmConfig{});
  EXPECT_EQ(a.log_likelihood, b.log_likelihood);
  EXPECT_THROW(fitGmm(std::vector<Vec2>{{0, 0}}, 2, GmmConfig{}), std::invalid_argument);
}

TEST(Ransac, VerticalLineInNormalForm) {
  // x = 5: the slope form y = m x + c cannot represent it.
  std::mt19937_64 gen(2);
  std::vector<Vec2> pts;
  addSegmentPoints(pts, {{5, -3}, {5, 3}}, 100, 0.05, gen);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int i = 0; i < 30; ++i) pts.push_back({u(gen) + 5.0, u(gen)});  // outliers
  const auto fit = ransacLine(pts, RansacConfig{});
  ASSERT_TRUE(fit.has_value());
  EXPECT_NEAR(std::abs(std::cos(fit->line.alpha)), 1.0, 0.01);
  EXPECT_NEAR(fit->line.d, 5.0, 0.1);
  EXPECT_GE(fit->inliers.size(), 100u);
  const auto again = ransacLine(pts, RansacConfig{});
  EXPECT_EQ(again->line.alpha, fit->line.alpha);
  EXPECT_EQ(again->inliers, fit->inliers);
}

TEST(Ransac, TooFewPoints) { EXPECT_FALSE(ransacLine({{1, 1}}, RansacConfig{}).has_value()); }

TEST(RefineLine, RobustToOutliersAndExact) {
  std::mt19937_64 gen(4);
  std::vector<Vec2> pts;
  const Line2 truth = Line2::throughPoint({1, 2}, {std::cos(1.2), std::sin(1.2)});
  addSegmentPoints(pts, {{1, 2}, {1 + 4 * std::cos(1.2), 2 + 4 * std::sin(1.2)}}, 200, 0.05, gen);
  for (int i = 0; i < 20; ++i) pts.push_back(pts[static_cast<std::size_t>(i * 9)] + truth.normal() * 0.8);
  const Line2 init = Line2::normalised(truth.alpha + 0.05, truth.d + 0.2);
  const Line2 l = refineLine(pts, init, 0.1);
  // Huber bounds the outliers' pull: plain least squares would be biased by 20 * 0.8 / 220 = 0.07 m.
  EXPECT_NEAR(wrapAngle(l.alpha - truth.alpha), 0.0, 0.01);
  EXPECT_NEAR(l.d, truth.d, 0.04);
}

TEST(Line2, NormalFormConventions) {
  const Line2 l = Line2::throughPoint({0, -2}, {1, 0});  // y = -2
  EXPECT_GE(l.d, 0.0);
  EXPECT_NEAR(l.d, 2.0, 1e-12);
  EXPECT_NEAR(l.signedDistance({3, -2}), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(l.signedDistance({3, 0})), 2.0, 1e-12);
}

TEST(TemplateFit, RecoversThePoseFromTwoWalls) {
  const DockTemplate tpl;
  const Pose2 truth{3.0, -1.0, 0.7};
  const Vec2 sensor{-4.0, -6.0};  // sees the outside of the right wall and of the back wall
  std::mt19937_64 gen(6);
  std::vector<Vec2> pts;
  const auto walls = tpl.walls(truth);
  // The faces the sensor sees: offset by t/2 towards it.
  for (int k : {1, 2}) {
    Segment s = walls[static_cast<std::size_t>(k)];
    const Vec2 u = (s.b - s.a).normalized();
    Vec2 n(-u.y(), u.x());
    if (n.dot(sensor - s.midpoint()) < 0) n = -n;
    addSegmentPoints(pts, {s.a + 0.05 * n, s.b + 0.05 * n}, 150, 0.05, gen);
  }
  const TemplateFit fit = fitDockTemplate(tpl, pts, sensor, Pose2{3.3, -0.8, 0.75}, TemplateFitConfig{});
  EXPECT_NEAR(fit.dock.x, truth.x, 0.02);
  EXPECT_NEAR(fit.dock.y, truth.y, 0.02);
  EXPECT_NEAR(wrapAngle(fit.dock.psi - truth.psi), 0.0, degToRad(0.5));
  const Eigen::LLT<Eigen::Matrix3d> llt(fit.covariance);  // positive definite
  EXPECT_EQ(llt.info(), Eigen::Success);
  EXPECT_LT(fit.covariance(0, 0), 0.01);
}

TEST(TemplateResidual, FacesAndEnds) {
  const DockTemplate tpl;
  const Vec2 inside{0.0, 0.0};
  WallRole role{};
  // A point on the inner face of the left wall, seen from inside the berth.
  EXPECT_NEAR(templateResidual(tpl, {0.0, 1.70}, inside, &role), 0.0, 1e-12);
  EXPECT_EQ(role, WallRole::Left);
  EXPECT_NEAR(templateResidual(tpl, {1.95, 0.3}, inside, &role), 0.0, 1e-12);
  EXPECT_EQ(role, WallRole::Back);
  // Beyond the open end of the right wall.
  EXPECT_NEAR(templateResidual(tpl, {-2.5, -1.75}, inside, &role), 0.5, 1e-12);
  EXPECT_EQ(role, WallRole::Right);
}

}  // namespace
}  // namespace berth::perception
