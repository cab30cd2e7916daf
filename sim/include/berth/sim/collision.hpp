// Contact and clearance of the vessel's hull rectangle against the World's walls.
//
// Contract: both shapes are closed oriented rectangles. contact() is true when they share a point
// (touching counts); minClearance() is the minimum Euclidean distance between the hull and any
// wall, 0 on contact. Zones: critical below `critical` (0.25 m), warning below `warning` (0.5 m).
// Allocation-free.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/sim/world.hpp"

#include <array>
#include <limits>

namespace berth::sim {

using Rectangle = std::array<Vec2, 4>;  ///< corners, in order around the rectangle

/// Separating-axis test for two rectangles.
bool rectanglesOverlap(const Rectangle& a, const Rectangle& b);
/// Distance between two rectangles, 0 when they overlap.
double rectangleDistance(const Rectangle& a, const Rectangle& b);

struct ClearanceResult {
  double clearance = std::numeric_limits<double>::infinity();  ///< +inf for a world without walls
  bool contact = false;
};

/// One pass over the walls: minimum clearance and contact of the hull at `pose`.
ClearanceResult hullClearance(const Footprint& hull, const Pose2& pose, const World& world);
inline bool contact(const Footprint& hull, const Pose2& pose, const World& world) {
  return hullClearance(hull, pose, world).contact;
}
inline double minClearance(const Footprint& hull, const Pose2& pose, const World& world) {
  return hullClearance(hull, pose, world).clearance;
}

enum class ClearanceZone { safe, warning, critical };

struct ClearanceZones {
  double critical = 0.25;  ///< m
  double warning = 0.5;    ///< m
  ClearanceZone classify(double clearance) const {
    if (clearance < critical) return ClearanceZone::critical;
    if (clearance < warning) return ClearanceZone::warning;
    return ClearanceZone::safe;
  }
};

}  // namespace berth::sim
