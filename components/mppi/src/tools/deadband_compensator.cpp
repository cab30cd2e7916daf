#include "berth/mppi/tools/deadband_compensator.hpp"

#include <algorithm>
#include <cmath>

namespace berth::mppi {

Thrusts DeadbandCompensator::apply(const Thrusts& wanted, const std::array<bool, kThrusterCount>& skip) {
  if (!active()) return wanted;
  Thrusts out = wanted;
  for (int j = 0; j < kThrusterCount; ++j) {
    if (skip[j] || !std::isfinite(wanted[j])) {
      carry_[j] = 0.0;
      continue;
    }
    if (std::abs(wanted[j]) >= d_) {  // the drive follows: nothing to round
      carry_[j] = 0.0;
      continue;
    }
    const double v = wanted[j] + carry_[j];
    const double y = std::abs(v) < 0.5 * d_ ? 0.0 : std::abs(v) < d_ ? std::copysign(d_, v) : v;
    out[j] = y;
    carry_[j] = std::clamp(v - y, -d_, d_);
  }
  return out;
}

}  // namespace berth::mppi
