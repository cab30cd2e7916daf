// What the controller knows of the berth: the estimate handed in by the caller (double, world
// frame) and its float form prepared once per cycle for the cost terms.
#pragma once

#include "berth/core/geometry.hpp"

#include <array>
#include <vector>

namespace berth::mppi {

/// The dock as the perception reports it. `dock` is the berthed pose (centre, and the heading a
/// berthed vessel has); `entry` the point in the open face; `walls` the detected wall segments.
struct DockEstimate {
  bool valid = false;
  Pose2 dock;
  Vec2 entry = Vec2::Zero();
  std::vector<Segment> walls;
  double age = 0.0;  ///< seconds since the scan the estimate comes from
  /// Wall segments seen in the last scan when no dock could be recognised (e.g. a single side
  /// wall seen from beside the dock): the explore behaviour looks around their ends.
  std::vector<Segment> observed_walls;
  /// Other walls near the vessel (e.g. a marina's other piers; berth_msgs WallSegment role
  /// UNKNOWN beside a detected dock): the clearance cost keeps off them too.
  std::vector<Segment> obstacles;
  /// A berthed vessel's heading less dock.psi: 0 for a slip (it points at the back wall), +90°
  /// alongside a quay (dock.psi points at the quay, the vessel lies along it, the quay to starboard).
  double berthed_heading_offset = 0.0;
};

inline constexpr int kMaxWalls = 8;

/// Float dock geometry and the entrance latch, shared read-only by all cost terms in a cycle.
struct DockContext {
  float cx = 0, cy = 0, psi = 0, cos_psi = 1, sin_psi = 0;  ///< dock pose (its axis)
  float cos_berth = 1, sin_berth = 0;                       ///< a berthed vessel's heading
  bool alongside = false;                                   ///< berthed_heading_offset != 0
  float ex = 0, ey = 0;                                     ///< entry point (world)
  int wall_count = 0;       ///< the dock's walls, then the obstacles
  int dock_wall_count = 0;  ///< the first ones are the dock's
  std::array<float, kMaxWalls> ax{}, ay{}, bx{}, by{};  ///< wall segments (world)
  /// Axis-aligned box (dock frame) around the dock's walls, used by the path-to-entry cost.
  float box_xmin = 0, box_xmax = 0, box_ymax = 0;
  float entry_xd = 0, entry_yd = 0;  ///< entry point in the dock frame
  bool entrance_latched = false;     ///< the vessel has reached the entry point: go in
};

/// Builds the float context from an estimate: its walls, then its obstacles (beyond kMaxWalls in
/// all, ignored).
DockContext makeDockContext(const DockEstimate& est, bool latched);

}  // namespace berth::mppi
