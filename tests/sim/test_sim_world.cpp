// World files (config/worlds, docs/worlds.md): the shipped worlds load and are what their comments
// say, and a bad file is refused with its file, entry and key named.
#include "berth/core/parameters.hpp"
#include "berth/sim/collision.hpp"
#include "berth/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

using namespace berth;
using namespace berth::sim;

namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseWorld(yaml, "bad.yaml");
  } catch (const params::ParameterError& e) {
    return e.what();
  }
  return "";
}

const char* kSlip = "berths:\n  - {id: A, pose: [10, -5, 0], length: 4, width: 3.5}\n";

}  // namespace

TEST(WorldFile, PaperIsTheDefaultDock) {
  const World file = loadWorldFile(worldFilePath("paper"));
  const World code = World::paper();
  ASSERT_EQ(file.walls.size(), code.walls.size());
  for (std::size_t i = 0; i < code.walls.size(); ++i) {
    EXPECT_EQ(file.walls[i].x, code.walls[i].x);
    EXPECT_EQ(file.walls[i].y, code.walls[i].y);
    EXPECT_EQ(file.walls[i].yaw, code.walls[i].yaw);
    EXPECT_EQ(file.walls[i].length, code.walls[i].length);
    EXPECT_EQ(file.walls[i].thickness, code.walls[i].thickness);
  }
  EXPECT_EQ(file.targetDock().entryPoint(), code.targetDock().entryPoint());
  EXPECT_EQ(file.berths.front().id, "paper");
}

TEST(WorldFile, MarinaHasSlipsOfSeveralSizesOccupiedSlipsAndAnAlongsideGap) {
  const World w = loadWorldFile(worldFilePath("marina"));
  int slips = 0, occupied = 0, alongside = 0;
  std::set<double> widths, lengths;
  for (const Berth& b : w.berths) {
    if (b.type == BerthType::kSlip) {
      ++slips;
      widths.insert(2.0 * b.dock.half_width);
      lengths.insert(b.dock.side_length);
      occupied += b.occupied;
    } else {
      ++alongside;
    }
  }
  EXPECT_GE(slips, 5);
  EXPECT_GE(widths.size(), 2u);
  EXPECT_GE(lengths.size(), 2u);
  EXPECT_GE(occupied, 2);
  EXPECT_EQ(alongside, 1);
  EXPECT_EQ(w.berths[w.target].id, "S1");
  EXPECT_FALSE(w.berths[w.target].occupied);
  // Every wall is a structure or a boat (the slips share the piers); boats come last.
  EXPECT_EQ(w.walls.size(), w.structures.size() + w.boats.size());
  EXPECT_EQ(w.walls.back().x, w.boats.back().hull.x);
  // A vessel berthed in a free slip, or alongside, touches nothing and clears every wall by
  // 0.2 m; one in an occupied slip touches the boat there.
  const Footprint hull;
  for (const Berth& b : w.berths) {
    EXPECT_EQ(contact(hull, b.dock.pose, w), b.occupied) << b.id;
    if (!b.occupied) EXPECT_GE(minClearance(hull, b.dock.pose, w), 0.2) << b.id;
  }
  // The alongside berth lies in a gap between two moored boats, its hull 0.5 m off the quay face at y = -20.
  const Berth& a = w.berths.back();
  EXPECT_NEAR(a.dock.pose.y - 0.5 * hull.beam, -20.0 + 0.5, 1e-9);
  int before = 0, after = 0;
  for (const MooredBoat& m : w.boats) {
    if (std::abs(m.hull.y - a.dock.pose.y) > 1.0) continue;
    (m.hull.x < a.dock.pose.x ? before : after) += 1;
  }
  EXPECT_EQ(before, 1);
  EXPECT_EQ(after, 1);
}

TEST(WorldFile, SlipDefaultsAndOwnWalls) {
  const World w = parseWorld(std::string(kSlip) + "  - {id: B, pose: [0, 0, 90], length: 3, width: 3, walls: [back]}\n",
                             "t.yaml");
  ASSERT_EQ(w.berths.size(), 2u);
  EXPECT_EQ(w.berths[0].dock.back_offset, 2.0);  // half the length
  EXPECT_EQ(w.berths[0].dock.thickness, DockSpec{}.thickness);
  EXPECT_NEAR(w.berths[1].dock.pose.psi, M_PI / 2, 1e-15);
  EXPECT_EQ(w.walls.size(), 3u + 1u);
  EXPECT_EQ(w.target, 0u);
}

TEST(WorldFile, BadFilesAreRefusedByName) {
  EXPECT_NE(errorOf("").find("bad.yaml: expected a map"), std::string::npos) << errorOf("");
  EXPECT_NE(errorOf("berth: []\n").find("bad.yaml: berth: expected one of the keys"), std::string::npos);
  EXPECT_NE(errorOf("structures: []\n").find("bad.yaml: berths: expected a list with at least one entry (missing)"),
            std::string::npos);
  EXPECT_NE(errorOf("berths: [1]\n").find("berths[0]: expected a map"), std::string::npos);
  const std::string widht = errorOf("berths:\n  - {id: A, pose: [1, 2, 0], length: 4, widht: 3}\n");
  EXPECT_NE(widht.find("bad.yaml: berths[0] (A): widht: expected one of the keys"), std::string::npos) << widht;
  const std::string no_width = errorOf("berths:\n  - {id: A, pose: [1, 2, 0], length: 4}\n");
  EXPECT_NE(no_width.find("berths[0] (A): width: expected a number in [0.2, 100] (missing)"), std::string::npos)
      << no_width;
  const std::string neg = errorOf("berths:\n  - {id: A, pose: [1, 2, 0], length: -4, width: 3}\n");
  EXPECT_NE(neg.find("length: expected a number in [0.1, 100], got '-4'"), std::string::npos) << neg;
  EXPECT_NE(errorOf("berths:\n  - {id: A, pose: [1, 2], length: 4, width: 3}\n").find("pose: expected [x (m), y (m), heading (deg)]"),
            std::string::npos);
  EXPECT_NE(errorOf("berths:\n  - {id: A, pose: [1, x, 0], length: 4, width: 3}\n").find("pose[1]: expected a number"),
            std::string::npos);
  EXPECT_NE(errorOf("berths:\n  - {id: A, type: pontoon, pose: [1, 2, 0]}\n").find("type: expected slip or alongside"),
            std::string::npos);
  EXPECT_NE(errorOf("berths:\n  - {id: A, type: alongside, pose: [1, 2, 0], width: 3}\n").find("width: expected no such key"),
            std::string::npos);
  EXPECT_NE(errorOf(std::string(kSlip) + "  - {id: A, pose: [0, 0, 0], length: 4, width: 3}\n").find("berths[1] (A): id: expected a name no other"),
            std::string::npos);
  EXPECT_NE(errorOf(std::string(kSlip) + "target: Z\n").find("bad.yaml: target: expected the id of a berth in this file, got 'Z'"),
            std::string::npos);
  EXPECT_NE(errorOf(std::string(kSlip) + "boats:\n  - {pose: [0, 0, 0], length: 3, beam: 1, berth: Q}\n").find("boats[0]: berth: expected the id"),
            std::string::npos);
  EXPECT_NE(errorOf(std::string(kSlip) + "structures:\n  - {pose: [0, 0, 0], length: 3}\n").find("structures[0]: thickness: expected a number"),
            std::string::npos);
  EXPECT_NE(errorOf(std::string(kSlip) + "  - {id: B, pose: [0, 0, 0], length: 4, width: 3, walls: [top]}\n").find("walls: expected a list of left, right, back (got 'top')"),
            std::string::npos);
  EXPECT_NE(errorOf("berths: [\n").find("bad.yaml: malformed YAML at line"), std::string::npos);
  try {
    loadWorldFile("/nonexistent/w.yaml");
    ADD_FAILURE() << "no throw";
  } catch (const params::ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/w.yaml: cannot open world file"), std::string::npos);
  }
}

TEST(WorldFile, NamesResolveToConfigWorldsAndPathsStayPaths) {
  EXPECT_NE(worldFilePath("marina").find("/worlds/marina.yaml"), std::string::npos);
  EXPECT_EQ(worldFilePath("./my.yaml"), "./my.yaml");
  EXPECT_EQ(worldFilePath("/a/b.yaml"), "/a/b.yaml");
}
