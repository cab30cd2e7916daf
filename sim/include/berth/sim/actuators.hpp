// Plant-model mismatch and actuator realism (realism.hpp, docs/realism.md).
//
// drawPlant(): the simulated vessel for one episode, each of m11, m22 (mass), m33 (inertia),
// d11..d33 (linear) and d11q..d33q (quadratic damping) scaled by its own factor uniform in
// [1 - f, 1 + f]; always ten draws from `rng` (zero bounds too), so one bound never shifts
// another's draw.
//
// ActuatorModel: what the drives do with the controller's (saturated) command at each physics
// step: a command latency (a delay line of physics steps), the dead-band (|f| < deadband -> 0),
// a per-thruster gain drawn per episode (four draws from the mismatch stream after drawPlant's),
// the thrusters' limits again, the plant's slower lag (time constant x lag_factor), and a
// failure drawn per episode from its own stream (rng_stream::kThrusterFault: always five draws):
// from the failure time on, the thruster delivers zero (stuck at zero, at once) or the thrust it
// was delivering at that moment (stuck).
#pragma once

#include "berth/core/rng.hpp"
#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"
#include "berth/sim/realism.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace berth::sim {

VesselParams drawPlant(const VesselParams& nominal, const MismatchSpec& spec, Rng& rng);

enum class ThrusterFault : std::uint8_t { none = 0, stuck_zero = 1, stuck_value = 2 };

/// The failure an episode will have (drawn at reset()).
struct PlannedFailure {
  bool fails = false;
  int thruster = -1;
  double time = -1.0;  ///< s
  ThrusterFault kind = ThrusterFault::none;
};

class ActuatorModel {
 public:
  ActuatorModel(const ThrusterLayout& nominal, const ActuatorSpec& spec, double physics_dt);

  /// New episode: drive commands and delay line at zero, gains from `mismatch_rng`, the failure
  /// from `seed`'s fault stream.
  void reset(std::uint64_t seed, Rng& mismatch_rng);
  /// One physics step starting at time t: `command` is the controller's saturated command;
  /// advances `actual` (N per thruster).
  void step(double t, const Thrusts& command, Thrusts& actual);

  const ActuatorSpec& spec() const { return spec_; }
  const Thrusts& gains() const { return gain_; }
  const PlannedFailure& plannedFailure() const { return planned_; }
  /// The command each drive is executing (after latency, dead-band and gain).
  const Thrusts& driveCommand() const { return drive_; }
  ThrusterFault fault(int i) const { return fault_[static_cast<std::size_t>(i)]; }
  double faultTime(int i) const { return fault_time_[static_cast<std::size_t>(i)]; }
  const ThrusterLayout& plantThrusters() const { return plant_; }

 private:
  ThrusterLayout plant_;
  ActuatorSpec spec_;
  double dt_;
  Thrusts gain_{1.0, 1.0, 1.0, 1.0}, drive_{}, stuck_{};
  std::vector<Thrusts> delay_line_;
  std::size_t delay_next_ = 0;
  PlannedFailure planned_;
  std::array<ThrusterFault, kThrusterCount> fault_{};
  std::array<double, kThrusterCount> fault_time_{-1.0, -1.0, -1.0, -1.0};
};

}  // namespace berth::sim
