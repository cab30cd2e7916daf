// Per-thruster health as a drive reports it (berth_msgs/ThrusterStatus): healthy, or failed and
// delivering a fixed thrust whatever the command (stuck at zero: stuck = 0). The rollouts hold a
// failed thruster at its stuck value, so MPPI allocates the motion to the working thrusters.
#pragma once

#include "berth/core/thrusters.hpp"

#include <array>

namespace berth::mppi {

struct ThrusterHealth {
  std::array<bool, kThrusterCount> failed{};  ///< true: the drive no longer follows its command
  Thrusts stuck{};                            ///< N, the thrust a failed drive delivers

  bool anyFailed() const {
    for (const bool f : failed) {
      if (f) return true;
    }
    return false;
  }
  /// `thrusts` with every failed thruster replaced by its stuck value.
  Thrusts apply(Thrusts thrusts) const {
    for (int i = 0; i < kThrusterCount; ++i) {
      if (failed[i]) thrusts[i] = stuck[i];
    }
    return thrusts;
  }
  bool operator==(const ThrusterHealth& o) const { return failed == o.failed && stuck == o.stuck; }
};

}  // namespace berth::mppi
