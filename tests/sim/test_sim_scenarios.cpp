// Scenario file loading (errors name file and key) and deterministic, collision-free draws.
#include "berth/sim/collision.hpp"
#include "berth/sim/scenarios.hpp"

#include <gtest/gtest.h>

#include <numbers>

using namespace berth;
using namespace berth;
using namespace berth::sim;

namespace {
const std::string kFile = std::string(BERTH_CONFIG_DIR) + "/scenarios.yaml";
const std::string kData = BERTH_TEST_DATA_DIR;

// The message of the ScenarioError thrown by loading `path`.
std::string loadError(const std::string& path) {
  try {
    loadScenarios(path);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scenarios, ShippedFileHasThePaperRegions) {
  const auto s = loadScenarios(kFile);
  ASSERT_EQ(s.size(), 6u);  // the paper's four and the marina's basin and south basin
  EXPECT_EQ(findScenario(s, "basin").x_max, 11.0);
  const auto& front = findScenario(s, "front");
  EXPECT_EQ(front.x_min, 4.0);
  EXPECT_EQ(front.x_max, 8.0);
  EXPECT_EQ(front.y_min, -7.0);
  EXPECT_EQ(front.y_max, -3.0);
  EXPECT_NEAR(front.psi_min, -std::numbers::pi / 4, 1e-12);
  const auto& side = findScenario(s, "side");
  EXPECT_NEAR(side.psi_min, -std::numbers::pi / 2, 1e-12);
  EXPECT_EQ(side.psi_max, 0.0);
  EXPECT_EQ(findScenario(s, "side_south").y_min, -11.0);
  EXPECT_NEAR(findScenario(s, "behind").psi_max, std::numbers::pi, 1e-12);
  EXPECT_THROW(findScenario(s, "nowhere"), ScenarioError);
}

TEST(Scenarios, ErrorsNameFileAndKey) {
  const std::string missing = loadError("/nonexistent/scenarios.yaml");
  EXPECT_NE(missing.find("/nonexistent/scenarios.yaml"), std::string::npos) << missing;
  const std::string bad_key = loadError(kData + "/scenarios_bad_key.yaml");
  EXPECT_NE(bad_key.find("scenarios_bad_key.yaml"), std::string::npos) << bad_key;
  EXPECT_NE(bad_key.find("scenarios.front.psi"), std::string::npos) << bad_key;
  const std::string bad_range = loadError(kData + "/scenarios_bad_range.yaml");
  EXPECT_NE(bad_range.find("scenarios.front.x"), std::string::npos) << bad_range;
  EXPECT_NE(bad_range.find("min <= max"), std::string::npos) << bad_range;
  const std::string no_y = loadError(kData + "/scenarios_missing_y.yaml");
  EXPECT_NE(no_y.find("scenarios.side.y"), std::string::npos) << no_y;
  EXPECT_NE(no_y.find("missing"), std::string::npos) << no_y;
}

TEST(Scenarios, DrawsAreInsideAndDeterministic) {
  const auto s = loadScenarios(kFile);
  const World w = World::paper();
  const Footprint hull;
  for (const auto& r : s) {
    double sx = 0.0;
    for (std::uint64_t seed = 0; seed < 200; ++seed) {
      const Pose2 p = drawStart(r, seed, w, hull);
      EXPECT_TRUE(r.contains(p)) << r.name << " seed " << seed;
      EXPECT_FALSE(contact(hull, p, w)) << r.name << " seed " << seed;
      const Pose2 q = drawStart(r, seed, w, hull);
      EXPECT_EQ(p.x, q.x);
      EXPECT_EQ(p.y, q.y);
      EXPECT_EQ(p.psi, q.psi);
      sx += p.x;
    }
    // Spread over the region, not stuck at a corner.
    EXPECT_NEAR(sx / 200, 0.5 * (r.x_min + r.x_max), 0.25 * (r.x_max - r.x_min)) << r.name;
  }
  const auto& front = findScenario(s, "front");
  EXPECT_NE(drawStart(front, 1).x, drawStart(front, 2).x);
}

TEST(Scenarios, RejectionAvoidsWalls) {
  // A region straddling the north side wall: the plain draw can collide, the checked one never.
  ScenarioRegion r{"straddle", "", 8.5, 11.5, -3.8, -1.8, -0.2, 0.2};
  const World w = World::paper();
  const Footprint hull;
  int plain_hits = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    plain_hits += contact(hull, drawStart(r, seed), w);
    EXPECT_FALSE(contact(hull, drawStart(r, seed, w, hull), w));
    EXPECT_GE(minClearance(hull, drawStart(r, seed, w, hull, 0.1), w), 0.1);
  }
  EXPECT_GT(plain_hits, 30);
  ScenarioRegion inside_wall{"wall", "", 10.0, 10.0, -3.25, -3.25, 0.0, 0.0};
  EXPECT_THROW(drawStart(inside_wall, 1, w, hull), ScenarioError);
}

TEST(Scenarios, ClutterLeavesStartsAndTheApproachFree) {
  const auto s = loadScenarios(kFile);
  const World w = loadWorldFile(worldFilePath("clutter"));
  const Footprint hull;
  for (const auto& r : s) {
    if (r.name == "basin" || r.name == "south_basin") continue;  // the marina's (below)
    for (std::uint64_t seed = 0; seed < 50; ++seed) {
      EXPECT_NO_THROW(drawStart(r, seed, w, hull, 0.25)) << r.name;
    }
    // The obstacles keep a margin from every start region (treated as a rectangle).
    const Rectangle box{Vec2{r.x_min, r.y_min}, Vec2{r.x_max, r.y_min}, Vec2{r.x_max, r.y_max}, Vec2{r.x_min, r.y_max}};
    ASSERT_EQ(w.walls.size(), 5u);  // the slip's three, the quay, the moored boat
    for (std::size_t k = 3; k < w.walls.size(); ++k) {
      EXPECT_GT(rectangleDistance(box, w.walls[k].corners()), 1.0) << r.name;
    }
  }
}

// The marina's basins lie 3 m (basin) and 1.4 m (south_basin, before the alongside berth) or more
// from every pier, quay and moored boat.
TEST(Scenarios, BasinLeavesTheMarinaFree) {
  const auto regions = loadScenarios(kFile);
  const World w = loadWorldFile(worldFilePath("marina"));
  ASSERT_GE(w.walls.size(), 10u);
  for (const auto& [name, margin] : {std::pair{"basin", 3.0}, std::pair{"south_basin", 1.4}}) {
    const auto& r = findScenario(regions, name);
    const Rectangle box{Vec2{r.x_min, r.y_min}, Vec2{r.x_max, r.y_min}, Vec2{r.x_max, r.y_max}, Vec2{r.x_min, r.y_max}};
    for (const Wall& wall : w.walls) EXPECT_GT(rectangleDistance(box, wall.corners()), margin) << name << ": " << wall.x << ", " << wall.y;
    for (std::uint64_t seed = 0; seed < 50; ++seed) EXPECT_NO_THROW(drawStart(r, seed, w, Footprint{}, 0.25));
  }
}
