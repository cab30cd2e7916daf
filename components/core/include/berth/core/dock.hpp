// The berth Berth docks into, as every layer describes it: the U-shaped slip (DockSpec) and the
// oriented rectangles its walls and any other obstacle are made of (Wall).
//
// DockSpec: `pose` is the berth centre and the heading of a vessel berthed inside (the paper's
// dock: (10, -5, 0), opening towards -x). Side-wall centre lines lie at +/-half_width across the
// berth and run side_length along it; the back wall's centre line lies back_offset ahead of the
// centre and spans 2*half_width + thickness, so it closes the corners. The open face is at
// centre - side_length/2 * dir and the entry point at centre - entry_distance * dir.
#pragma once

#include "berth/core/geometry.hpp"

#include <array>
#include <cmath>

namespace berth {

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

}  // namespace berth
