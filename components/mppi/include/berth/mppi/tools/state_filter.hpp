// Filtering of the navigation solution and the dock estimate for the controller.
//
// StateFilter: a complementary filter of position and heading. The odometry's velocities (an
// INS's, or the simulator's) are far less noisy than its position and heading (GNSS-like white
// noise of centimetres); at the berth MPPI answers each noisy position with a command, and that
// jitter is the residual speed. The filter integrates the measured body velocities and pulls
// the result towards each measured pose with gain 1 - exp(-dt / tau): white noise of std s gives
// about s sqrt(dt / 2 tau), with no lag for motion the velocities show. An innovation beyond
// `gate` (a multipath jump) is not followed; if it persists `gate_timeout` the filter restarts
// at the measurement (the vessel really is elsewhere).
//
// DockFilter: the dock does not move; each new estimate (every scan, with the LiDAR's and the
// odometry's noise at that scan) is averaged into the one driven to, with time constant tau,
// restarting when an estimate differs by more than `gate` (a new dock, or a re-detection).
#pragma once

#include "berth/core/vessel_model.hpp"
#include "berth/mppi/models/dock.hpp"

namespace berth::mppi {

struct StateFilterSettings {
  bool enabled = false;
  double position_time_constant = 2.0;  ///< s
  double heading_time_constant = 2.0;   ///< s
  double gate = 0.15;                   ///< m, innovation not followed beyond
  double heading_gate = 0.1;            ///< rad
  double gate_timeout = 3.0;            ///< s, then restart at the measurement
  double dock_time_constant = 0.0;      ///< s, dock estimate averaging (0: off)
  double dock_gate = 0.3;               ///< m, a dock estimate this far off restarts the average
};

class StateFilter {
 public:
  explicit StateFilter(StateFilterSettings s) : s_(s) {}
  void reset() { started_ = false; }
  /// The filtered state for the measurement `dt` after the previous one (velocities passed through).
  VesselState update(const VesselState& measured, double dt);

 private:
  StateFilterSettings s_;
  bool started_ = false;
  VesselState est_{};
  double outside_ = 0.0;  ///< s the innovation has been beyond the gate
};

class DockFilter {
 public:
  explicit DockFilter(StateFilterSettings s) : s_(s) {}
  void reset() { started_ = false; }
  /// The averaged estimate; `dt` since the last call. Invalid estimates pass unchanged.
  DockEstimate update(const DockEstimate& est, double dt);

 private:
  StateFilterSettings s_;
  bool started_ = false;
  Pose2 dock_{};
  Vec2 entry_ = Vec2::Zero();
};

}  // namespace berth::mppi
