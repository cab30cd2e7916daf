// The static world of the simulator: berths, the walls everything is made of (oriented
// rectangles), and moored boats. Worlds are files (config/worlds/*.yaml, docs/worlds.md):
// `paper` is the one U-shaped slip of the paper, `clutter` adds a quay wall and a moored boat,
// `marina` a quay with a row of slips on shared finger piers and a stretch for alongside berthing.
//
// The dock and wall types are the ground floor's (berth/core/dock.hpp).
#pragma once

#include "berth/core/dock.hpp"

#include <array>
#include <string>
#include <vector>

namespace berth::params {
class Parameters;
}

namespace berth::sim {

enum class BerthType {
  kSlip,       ///< a U: two side walls and a back wall; `dock` gives its size
  kAlongside,  ///< a pose at a stand-off from a quay face; `dock.pose` only
};
const char* toString(BerthType t);

struct Berth {
  std::string id;
  BerthType type = BerthType::kSlip;
  DockSpec dock;          ///< the berthed pose, and for a slip the U's dimensions
  /// Which of its walls a slip adds (left side, right side, back; see DockSpec::walls): a row of
  /// slips on shared finger piers lists the piers as structures instead.
  std::array<bool, 3> own_walls{true, true, true};
  bool occupied = false;  ///< a moored boat lies in it (set by the world file's `boats`)
};

struct MooredBoat {
  std::string id;
  Wall hull;          ///< also one of World::walls
  std::string berth;  ///< the berth it lies in, or empty
};

struct World {
  std::vector<Berth> berths;
  std::vector<Wall> structures;  ///< quays, piers, clutter: walls of no berth
  std::vector<MooredBoat> boats;
  std::size_t target = 0;  ///< index of the berth the episode test judges
  /// world.target=any_free: the episode judges whichever free berth (slip or alongside) the vessel is nearest
  /// (the perception chooses the berth: berths.target); `target` is then the file's.
  bool any_free_target = false;
  /// Every wall the LiDAR sees and the hull can touch: the berths' own, the structures, the boats'
  /// hulls. Made by rebuildWalls() (addDock calls it).
  std::vector<Wall> walls;

  void rebuildWalls();

  /// The berth the episode judges (the world has at least one: the Simulator checks).
  const DockSpec& targetDock() const { return berths.at(target).dock; }
  /// Adds a slip with all three of its walls.
  void addDock(const DockSpec& dock, const std::string& id = "slip");

  /// The paper's world: one DockSpec{} slip in open water (the default of berth_sim).
  static World paper();
};

/// A world file's path: NAME (letters, digits, '_', '-') is $BERTH_CONFIG_DIR/worlds/NAME.yaml,
/// anything else a path as given.
std::string worldFilePath(const std::string& name_or_path);
/// Reads and validates a world file (format: docs/worlds.md). Throws params::ParameterError naming
/// the file, the entry and the key, with the value expected.
World loadWorldFile(const std::string& path);
/// The same from YAML text; `origin` names it in errors.
World parseWorld(const std::string& yaml, const std::string& origin);

/// Reads world.file (NAME|PATH, default paper), world.target (a berth id, default the file's
/// target; any_free: any free berth), world.dock.{pose ([x, y, theta] in m, m, RAD), side_length, half_width, back_offset,
/// thickness, entry_distance} (each one given reshapes the target slip) and world.extra_walls
/// (flat list, 5 numbers per wall: x, y, yaw, length, thickness). Throws params::ParameterError
/// on a bad value or file.
World worldFromParameters(params::Parameters& p);

}  // namespace berth::sim
