// The static world of the simulator: walls as oriented rectangles, the U-shaped berth that
// produces three of them, and two presets.
//
// The dock and wall types are the ground floor's (berth/core/dock.hpp).
//
// Presets: `paper` is the one dock; `clutter` adds a 30 m quay wall along y = -13 (south of every
// start region) and a moored 3 m x 1.2 m boat north-west of the dock at (2.5, -1.0), clear of the
// front approach box x in [4, 8], y in [-7, -3] and of the side start region.
#pragma once

#include "berth/core/dock.hpp"

#include <string>
#include <vector>

namespace berth::params {
class Parameters;
}

namespace berth::sim {

struct World {
  std::vector<DockSpec> docks;
  std::vector<Wall> walls;  ///< every wall: the docks' walls and any other obstacle

  void addDock(const DockSpec& dock);

  static World paper();
  static World clutter();
  /// The obstacles `clutter` adds to `paper`.
  static std::vector<Wall> clutterObstacles();
};

/// Reads world.preset (paper|clutter), world.dock.pose ([x, y, theta] in m, m, RAD),
/// world.dock.{side_length, half_width, back_offset, thickness, entry_distance} and
/// world.extra_walls (flat list, 5 numbers per wall: x, y, yaw, length, thickness).
/// The dock keys reshape the preset's dock. Throws params::ParameterError on a bad value.
World worldFromParameters(params::Parameters& p);

}  // namespace berth::sim
