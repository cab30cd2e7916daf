// The excitation manoeuvre for identification: a seeded, bounded random binary-like sequence
// (PRBS with several levels and random hold times) on the surge force, the sway force and the
// yaw moment at once, allocated to the four thrusters and kept within their limits. A safe area
// keeps the vessel near where it started: beyond `radius` the surge and sway forces push it back
// towards the centre (the yaw excitation goes on), and beyond `max_speed` the force along the
// motion is cut (likewise the yaw moment beyond `max_yaw_rate`). Deterministic: the same seed and the same states give the same commands.
// Plain C++, no DDS (berth_excite wires it to /odom and /cmd_thrust).
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/core/rng.hpp"
#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"

#include <array>
#include <cstdint>

namespace berth::identify {

struct ExcitationConfig {
  std::uint64_t seed = 1;
  double amplitude = 0.8;      ///< fraction of each axis' largest force the levels reach
  double min_hold_s = 0.5;     ///< shortest time a level is held
  double max_hold_s = 4.0;     ///< longest
  double radius = 12.0;        ///< m: the safe area around the start
  double max_speed = 1.0;      ///< m/s
  double max_yaw_rate = 1.0;   ///< rad/s: beyond it the yaw moment that would turn faster is cut
  double return_gain = 0.5;    ///< fraction of the axis force per metre beyond the radius
  std::array<bool, 3> axes{true, true, true};  ///< surge, sway, yaw: which are excited (one at a time on a real boat)
};

class Excitation {
 public:
  Excitation(const ExcitationConfig& cfg, const ThrusterLayout& layout);

  /// The thrusts for time t (s, non-decreasing between calls) and the measured state; the first
  /// call sets the safe area's centre to the state's position.
  Thrusts command(double t, const VesselState& state);

  /// The body force the last command asked for (before allocation and saturation).
  const BodyForce& demanded() const { return demand_; }
  /// Each axis' largest force (X, Y N; N N m) the thrusters can make alone.
  const std::array<double, 3>& axisLimits() const { return limit_; }

 private:
  Thrusts allocate(const BodyForce& f) const;

  ExcitationConfig cfg_;
  ThrusterLayout layout_;
  Rng rng_;
  std::array<double, 3> limit_{};
  std::array<double, 3> level_{};
  std::array<double, 3> until_{};
  bool started_ = false;
  Vec2 centre_{0.0, 0.0};
  BodyForce demand_{0.0, 0.0, 0.0};
};

}  // namespace berth::identify
