// LiDAR against hand-placed walls: exact geometric ranges, the grazing case, the dock's open face,
// misses, the mount offset, and noise / dropout statistics.
#include "berth/sim/lidar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

using namespace berth;
using namespace berth;
using namespace berth::sim;

namespace {
constexpr double kPi = std::numbers::pi;

LidarSpec noiseless(int rays = 3600) {
  LidarSpec s;
  s.num_rays = rays;
  s.angle_increment = 2 * kPi / rays;
  s.noise_sigma = 0.0;
  return s;
}
// Ray index for a LiDAR-frame angle (default spec: ray i at -pi + i * 0.1 deg).
std::size_t rayAt(double angle_deg) { return static_cast<std::size_t>(std::lround((angle_deg + 180.0) * 10.0)); }
}  // namespace

TEST(Lidar, WallAheadGivesPerpendicularAndSlantRanges) {
  World w;
  w.walls.push_back(Wall{5.05, 0.0, kPi / 2, 20.0, 0.1});  // face at x = 5
  LidarSimulator lidar(noiseless());
  Rng rng(1);
  std::vector<float> r;
  lidar.scan(w, Pose2{0, 0, 0}, rng, r);
  ASSERT_EQ(r.size(), 3600u);
  EXPECT_NEAR(r[rayAt(0.0)], 5.0, 1e-5);
  EXPECT_NEAR(r[rayAt(30.0)], 5.0 / std::cos(kPi / 6), 1e-5);
  EXPECT_NEAR(r[rayAt(-45.0)], 5.0 * std::sqrt(2.0), 1e-5);
  EXPECT_TRUE(std::isinf(r[rayAt(180.0 - 0.1)]));  // looking away: no return
  EXPECT_GT(r[rayAt(180.0 - 0.1)], 0.0f);
  EXPECT_TRUE(std::isinf(r[rayAt(90.0)]));  // parallel to the wall
}

TEST(Lidar, VesselPoseRotatesTheScan) {
  World w;
  w.walls.push_back(Wall{5.05, 0.0, kPi / 2, 20.0, 0.1});
  LidarSimulator lidar(noiseless());
  Rng rng(1);
  std::vector<float> r;
  lidar.scan(w, Pose2{1.0, 0.0, kPi / 2}, rng, r);  // facing north, the wall is on the right
  EXPECT_NEAR(r[rayAt(-90.0)], 4.0, 1e-5);
  EXPECT_TRUE(std::isinf(r[rayAt(0.0)]));
}

TEST(Lidar, GrazingRayAlongAFaceHitsItsNearEnd) {
  World w;
  w.walls.push_back(Wall{5.0, 0.05, 0.0, 2.0, 0.1});  // bottom face on y = 0, from x = 4 to 6
  EXPECT_NEAR(LidarSimulator::castRay(w, {0.0, 0.0}, 0.0), 4.0, 1e-12);
  EXPECT_TRUE(std::isinf(LidarSimulator::castRay(w, {0.0, -1e-6}, 0.0)));  // just below: misses
  LidarSimulator lidar(noiseless());
  Rng rng(1);
  std::vector<float> r;
  lidar.scan(w, Pose2{}, rng, r);
  EXPECT_NEAR(r[rayAt(0.0)], 4.0, 1e-5);
}

TEST(Lidar, RotatedRectangleHitsAtItsVertex) {
  World w;
  w.walls.push_back(Wall{5.0, 0.0, kPi / 4, 1.0, 1.0});  // a diamond: vertex at x = 5 - sqrt(0.5)
  EXPECT_NEAR(LidarSimulator::castRay(w, {0.0, 0.0}, 0.0), 5.0 - std::sqrt(0.5), 1e-12);
  // From above, straight down onto the upper vertex (5, sqrt(0.5)).
  EXPECT_NEAR(LidarSimulator::castRay(w, {5.0, 3.0}, -kPi / 2), 3.0 - std::sqrt(0.5), 1e-12);
  // Just past the vertex the ray misses.
  EXPECT_TRUE(std::isinf(LidarSimulator::castRay(w, {0.0, 0.72}, 0.0)));
}

TEST(Lidar, RaysThroughTheOpenFaceHitTheBackWall) {
  const World w = World::paper();
  LidarSimulator lidar(noiseless());
  Rng rng(1);
  std::vector<float> r;
  // From (4, -5) heading +x: back wall front face at x = 12 - 0.05.
  lidar.scan(w, Pose2{4.0, -5.0, 0.0}, rng, r);
  EXPECT_NEAR(r[rayAt(0.0)], 7.95, 1e-5);
  // A ray through the opening towards the inner face of the north side wall (y = -3.3).
  const double ang = std::atan2(1.7, 6.0);  // reaches y = -3.3 at x = 10
  EXPECT_NEAR(LidarSimulator::castRay(w, {4.0, -5.0}, ang), std::hypot(6.0, 1.7), 1e-9);
  // Inside the berth looking out through the open face: nothing.
  lidar.scan(w, Pose2{10.0, -5.0, 0.0}, rng, r);
  EXPECT_TRUE(std::isinf(r[rayAt(180.0 - 0.1)]));
  EXPECT_NEAR(r[rayAt(0.0)], 1.95, 1e-5);
  EXPECT_NEAR(r[rayAt(90.0)], 1.7, 1e-5);
  EXPECT_NEAR(r[rayAt(-90.0)], 1.7, 1e-5);
}

TEST(Lidar, RangeMaxAndEmptyWorld) {
  World w;
  LidarSimulator lidar(noiseless(360));
  Rng rng(1);
  std::vector<float> r;
  lidar.scan(w, Pose2{}, rng, r);
  for (float v : r) EXPECT_TRUE(std::isinf(v) && v > 0);
  w.walls.push_back(Wall{60.0, 0.0, kPi / 2, 10.0, 0.1});  // beyond range_max 50
  lidar.scan(w, Pose2{}, rng, r);
  EXPECT_TRUE(std::isinf(r[180]));
}

TEST(Lidar, MountOffsetShiftsTheOrigin) {
  World w;
  w.walls.push_back(Wall{5.05, 0.0, kPi / 2, 20.0, 0.1});
  LidarSpec s = noiseless();
  s.mount = Pose2{0.5, 0.0, kPi / 2};  // 0.5 m forward, rotated left
  LidarSimulator lidar(s);
  Rng rng(1);
  std::vector<float> r;
  lidar.scan(w, Pose2{0, 0, 0}, rng, r);
  EXPECT_NEAR(r[rayAt(-90.0)], 4.5, 1e-5);  // LiDAR -90 deg = vessel forward
}

TEST(Lidar, NoiseIsUnbiasedWithSigma) {
  // A closed box around the sensor: every ray hits.
  World box;
  for (int k = 0; k < 4; ++k) {
    const double a = k * kPi / 2;
    box.walls.push_back(Wall{10.0 * std::cos(a), 10.0 * std::sin(a), a + kPi / 2, 22.0, 0.2});
  }
  LidarSpec s = noiseless();
  s.noise_sigma = 0.1;
  LidarSimulator noisy(s), exact(noiseless());
  Rng rng(42), unused(1);
  std::vector<float> rn, re;
  exact.scan(box, Pose2{}, unused, re);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int k = 0; k < 20; ++k) {
    noisy.scan(box, Pose2{}, rng, rn);
    for (std::size_t i = 0; i < rn.size(); ++i) {
      ASSERT_TRUE(std::isfinite(re[i]));
      const double e = rn[i] - re[i];
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.003);
  EXPECT_NEAR(sd, 0.1, 0.003);
}

TEST(Lidar, NoisyRangeClampedToRangeMin) {
  World w;
  w.walls.push_back(Wall{0.2, 0.0, kPi / 2, 4.0, 0.1});  // face at 0.15 m, close to range_min
  LidarSpec s = noiseless();
  s.noise_sigma = 0.5;
  LidarSimulator lidar(s);
  Rng rng(3);
  std::vector<float> r;
  int clamped = 0;
  for (int k = 0; k < 10; ++k) {
    lidar.scan(w, Pose2{}, rng, r);
    for (float v : r) {
      if (std::isfinite(v)) {
        EXPECT_GE(v, static_cast<float>(s.range_min));
        clamped += v == static_cast<float>(s.range_min);
      }
    }
  }
  EXPECT_GT(clamped, 100);
}

TEST(Lidar, DropoutRate) {
  const World w = World::paper();
  LidarSpec s = noiseless();
  s.dropout_probability = 0.3;
  LidarSimulator lidar(s), exact(noiseless());
  Rng rng(7);
  std::vector<float> r, re;
  exact.scan(w, Pose2{6.0, -5.0, 0.0}, rng, re);
  int hits = 0, dropped = 0;
  for (int k = 0; k < 20; ++k) {
    lidar.scan(w, Pose2{6.0, -5.0, 0.0}, rng, r);
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (!std::isfinite(re[i])) {
        EXPECT_TRUE(std::isinf(r[i]));
        continue;
      }
      ++hits;
      if (std::isinf(r[i])) ++dropped;
      else EXPECT_FLOAT_EQ(r[i], re[i]);
    }
  }
  ASSERT_GT(hits, 5000);
  EXPECT_NEAR(static_cast<double>(dropped) / hits, 0.3, 0.02);
}
