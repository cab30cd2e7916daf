// How far apart a scan's returns lie along a wall (internal to berth_perception_lib): the face
// extents (berth_survey.cpp) and the pier faces seen at a grazing angle (pier_tip.cpp) follow a
// wall's returns over the holes this allows.
#pragma once

#include "berth/core/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace berth::perception {

/// The longest hole between neighbouring returns along a wall (direction u, unit) at its point p,
/// seen from `sensor` at `slant` (m) off the wall's line: 2.5 times the spacing the rays' angle step
/// gives there (r^2 angle_increment / slant: a metre and more at 13 m from 0.3 m off the line), plus
/// 3 `noise` (m, one sigma of the range noise) as much as the rays run along the wall (the range
/// noise moves a grazing return along it); clamped to [min_gap, max_gap].
inline double returnGap(const Vec2& sensor, const Vec2& p, const Vec2& u, double slant, double angle_increment,
                        double noise, double min_gap, double max_gap) {
  const Vec2 ray = p - sensor;
  const double r = ray.norm();
  const double along_noise = 3.0 * noise * std::abs(ray.dot(u)) / std::max(r, 1e-9);
  return std::clamp(2.5 * r * r * angle_increment / std::max(0.05, slant) + along_noise, min_gap, max_gap);
}

}  // namespace berth::perception
