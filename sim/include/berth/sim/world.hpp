// The static world of the simulator: walls as oriented rectangles, the U-shaped berth that
// produces three of them, and two presets.
//
// DockSpec: `pose` is the berth centre and the heading of a vessel berthed inside (the paper's
// dock: (10, -5, 0), opening towards -x). Side-wall centre lines lie at +/-half_width across the
// berth and run side_length along it; the back wall's centre line lies back_offset ahead of the
// centre and spans 2*half_width + thickness, so it closes the corners. The open face is at
// centre - side_length/2 * dir and the entry point at centre - entry_distance * dir.
//
// Presets: `paper` is the one dock; `clutter` adds a 30 m quay wall along y = -13 (south of every
// start region) and a moored 3 m x 1.2 m boat north-west of the dock at (2.5, -1.0), clear of the
// front approach box x in [4, 8], y in [-7, -3] and of the side start region.
#pragma once

#include "berth/geometry.hpp"

#include <array>
#include <string>
#include <vector>

namespace berth::params {
class Parameters;
}

namespace berth::sim {

/// An oriented rectangle: centre (x, y), yaw of its long axis, length along it, thickness across.
struct Wall {
  double x = 0.0, y = 0.0, yaw = 0.0;
  double length = 1.0, thickness = 0.1;

  Pose2 pose() const { return {x, y, yaw}; }
  /// Corners in the world frame (same order as Footprint::bodyCorners).
  std::array<Vec2, 4> corners() const { return Footprint{length, thickness}.corners(pose()); }
};

struct DockSpec {
  Pose2 pose{10.0, -5.0, 0.0};
  double side_length = 4.0;
  double half_width = 1.75;
  double back_offset = 2.0;
  double thickness = 0.1;
  double entry_distance = 2.0;

  Vec2 direction() const { return {std::cos(pose.psi), std::sin(pose.psi)}; }
  Vec2 entryPoint() const { return pose.position() - entry_distance * direction(); }
  /// Side wall (left of the berth axis), side wall (right), back wall.
  std::array<Wall, 3> walls() const;
};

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
