// Latency compensation: the odometry sample stamped t reaches the controller `odometry_delay`
// later, and the command computed from it acts on the vessel `command_latency` after that. The
// rollouts must therefore start at t + D (D = the sum), not at t. Between t and t + D the vessel
// moves under commands that were already sent: the compensator records each command with the
// time it starts to act (its cycle's stamp + D) and integrates the one vessel model
// (berth::vesselStepRk4) and the thrusters' lag (ThrusterLayout::updateActual) from the
// measurement over [t, t + D], with the disturbance estimate. It also tracks the thrust at the
// measurement times (what the disturbance observer must compare against).
//
//   LatencyCompensator lc(settings, vessel, layout, dt);
//   lc.advanceTo(t);                            // thrust at the measurement time t
//   auto p = lc.predict(measured, health, fx, fy, n);   // state and thrust at t + D
//   lc.record(t, command);                      // acts from t + D
#pragma once

#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"
#include "berth/mppi/models/thruster_health.hpp"

#include <deque>

namespace berth::mppi {

struct LatencySettings {
  double odometry_delay = 0.0;   ///< s, measurement stamp -> odometry delivered to the controller
  double command_latency = 0.0;  ///< s, command sent -> the drives act on it
  int substeps = 10;             ///< integration steps per control period
  double total() const { return odometry_delay + command_latency; }
};

struct PredictedState {
  VesselState state{};
  Thrusts actual{};  ///< thrust at the predicted time
};

class LatencyCompensator {
 public:
  LatencyCompensator(LatencySettings s, const VesselParams& vessel, const ThrusterLayout& layout, double dt);

  bool active() const { return s_.total() > 0.0; }
  const LatencySettings& settings() const { return s_; }
  /// Forget the commands; the next advanceTo() starts from `actual`.
  void reset(const Thrusts& actual);
  /// Advances the believed thrust to the measurement time t (lag over the commands acting).
  const Thrusts& advanceTo(double t, const ThrusterHealth& health);
  const Thrusts& actualAtMeasurement() const { return actual_; }
  /// The state and thrust at (last advanceTo time) + D, from `measured` at that time.
  PredictedState predict(const VesselState& measured, const ThrusterHealth& health, double fx_world,
                         double fy_world, double n) const;
  /// The command answered to the measurement stamped t: it acts from t + D.
  void record(double t, const Thrusts& command);
  /// The command acting at time tau (the newest one started by then; before any: the first thrust).
  Thrusts commandAt(double tau) const;

 private:
  struct Sent {
    double start;
    Thrusts command;
  };
  LatencySettings s_;
  VesselParams vessel_;
  ThrusterLayout layout_;
  double dt_;
  std::deque<Sent> sent_;
  Thrusts initial_{};
  Thrusts actual_{};
  double t_ = 0.0;
  bool started_ = false;
};

}  // namespace berth::mppi
