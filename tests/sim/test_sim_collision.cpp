// Contact and clearance on hand-made cases with known answers.
#include "berth/sim/collision.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace berth;
using namespace berth;
using namespace berth::sim;

namespace {
constexpr double kPi = std::numbers::pi;
World oneWall(const Wall& w) {
  World world;
  world.walls.push_back(w);
  return world;
}
const Footprint kHull{1.5, 1.0};
}  // namespace

TEST(Collision, KnownDistanceAxisAligned) {
  // Wall face at x = 3; hull bow at x = 0.75.
  const World w = oneWall(Wall{3.05, 0.0, kPi / 2, 10.0, 0.1});
  const auto c = hullClearance(kHull, Pose2{0, 0, 0}, w);
  EXPECT_FALSE(c.contact);
  EXPECT_NEAR(c.clearance, 2.25, 1e-12);
  // Rotated 90 deg: the beam side faces the wall, 0.5 m half-beam.
  EXPECT_NEAR(minClearance(kHull, Pose2{0, 0, kPi / 2}, w), 2.5, 1e-12);
}

TEST(Collision, RotatedHullCornerDistance) {
  const World w = oneWall(Wall{3.05, 0.0, kPi / 2, 10.0, 0.1});
  // Rotated 45 deg: the farthest corner reaches x = (0.75 + 0.5) / sqrt(2).
  const double reach = (0.75 + 0.5) / std::sqrt(2.0);
  EXPECT_NEAR(minClearance(kHull, Pose2{0, 0, kPi / 4}, w), 3.0 - reach, 1e-12);
}

TEST(Collision, CornerToCornerDistance) {
  // A small square wall diagonally off the bow-left corner (0.75, 0.5).
  const World w = oneWall(Wall{2.75, 2.5, 0.0, 1.0, 1.0});  // nearest corner (2.25, 2.0)
  EXPECT_NEAR(minClearance(kHull, Pose2{}, w), std::hypot(1.5, 1.5), 1e-12);
}

TEST(Collision, TouchingCountsAsContact) {
  const World w = oneWall(Wall{0.8, 0.0, kPi / 2, 4.0, 0.1});  // face at x = 0.75 exactly
  const auto c = hullClearance(kHull, Pose2{}, w);
  EXPECT_TRUE(c.contact);
  EXPECT_EQ(c.clearance, 0.0);
  EXPECT_FALSE(contact(kHull, Pose2{-0.01, 0, 0}, w));
  EXPECT_NEAR(minClearance(kHull, Pose2{-0.01, 0, 0}, w), 0.01, 1e-12);
}

TEST(Collision, OverlapAndRotatedSeparation) {
  const World w = oneWall(Wall{0.5, 0.0, 0.3, 4.0, 0.1});  // through the hull
  EXPECT_TRUE(contact(kHull, Pose2{}, w));
  // Two rotated rectangles whose bounding boxes overlap but which are separated (SAT needs the
  // rotated axes): a thin wall at 45 deg just past the bow-left corner.
  const Rectangle hull = kHull.corners(Pose2{});
  const Vec2 corner{0.75, 0.5};
  const Vec2 n = Vec2{1, 1}.normalized();
  const Vec2 centre = corner + (0.05 + 0.02) * n;  // 2 cm gap along the diagonal
  const Rectangle wall = Wall{centre.x(), centre.y(), -kPi / 4, 2.0, 0.1}.corners();
  EXPECT_FALSE(rectanglesOverlap(hull, wall));
  EXPECT_NEAR(rectangleDistance(hull, wall), 0.02, 1e-9);
  const Rectangle closer = Wall{corner.x() + 0.03 * n.x(), corner.y() + 0.03 * n.y(), -kPi / 4, 2.0, 0.1}.corners();
  EXPECT_TRUE(rectanglesOverlap(hull, closer));
}

TEST(Collision, DockedVesselClearanceInThePaperWorld) {
  const World w = World::paper();
  const auto c = hullClearance(kHull, Pose2{10.0, -5.0, 0.0}, w);
  EXPECT_FALSE(c.contact);
  // Side walls' inner faces at y = -5 +/- 1.7; hull half-beam 0.5 -> 1.2. Back face at 11.95; bow at 10.75.
  EXPECT_NEAR(c.clearance, 1.2, 1e-12);
  EXPECT_TRUE(contact(kHull, Pose2{11.3, -5.0, 0.0}, w));
  EXPECT_TRUE(std::isinf(minClearance(kHull, Pose2{}, World{})));
}

TEST(Collision, Zones) {
  ClearanceZones z;
  EXPECT_EQ(z.classify(0.1), ClearanceZone::critical);
  EXPECT_EQ(z.classify(0.25), ClearanceZone::warning);
  EXPECT_EQ(z.classify(0.49), ClearanceZone::warning);
  EXPECT_EQ(z.classify(0.5), ClearanceZone::safe);
  z.warning = 1.0;
  EXPECT_EQ(z.classify(0.7), ClearanceZone::warning);
}
