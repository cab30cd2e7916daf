// Dead-band compensation: a drive that gives no thrust for a command below its dead-band d
// (and the command's thrust above it) cannot make a small thrust at all, and at the berth the
// controller's thrusts are mostly small. The compensator rounds each thruster's command to what
// the drive can do, 0 or at least d, with sigma-delta error feedback: the rounding error is
// carried to the next cycle, so over a few cycles the delivered thrust averages the command
// (the drives' lag smooths the rest). Deterministic.
//
//   |v| < d/2 -> 0,   d/2 <= |v| < d -> sign(v) d,   else v,   with v = command + carried error
#pragma once

#include "berth/core/thrusters.hpp"

namespace berth::mppi {

class DeadbandCompensator {
 public:
  explicit DeadbandCompensator(double deadband = 0.0) : d_(deadband > 0.0 ? deadband : 0.0) {}
  bool active() const { return d_ > 0.0; }
  double deadband() const { return d_; }
  /// The commands to send for the thrusts wanted (unchanged when inactive). `skip[j]`: leave
  /// thruster j as it is (a failed drive) and carry nothing for it.
  Thrusts apply(const Thrusts& wanted, const std::array<bool, kThrusterCount>& skip = {});
  void reset() { carry_ = {}; }

 private:
  double d_;
  Thrusts carry_{};
};

}  // namespace berth::mppi
