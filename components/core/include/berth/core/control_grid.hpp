// The control grid: control step k runs at t = k * period. A controller answers the first
// odometry sample at or after each tick — exactly on it from berth_sim (its odometry is
// stamped on the grid), just after it from a GNSS/INS or robot_localization at their own rate.
#pragma once

#include <cmath>
#include <cstdint>

namespace berth {

/// The control step an odometry stamp t falls in: k when t is on tick k (within 1 us), else the
/// last tick before t. A controller runs a cycle when this is larger than the last step it ran.
inline std::int64_t controlStepOf(double t, double period) {
  const auto nearest = static_cast<std::int64_t>(std::llround(t / period));
  if (std::abs(t - static_cast<double>(nearest) * period) <= 1e-6) return nearest;
  return static_cast<std::int64_t>(std::floor(t / period));
}

}  // namespace berth
