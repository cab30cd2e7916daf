// Thrust allocation tau = B f for Berth's four thrusters, with saturation, a thrust-rate limit
// and an optional first-order lag per thruster. Shared by the simulator and the MPPI rollouts.
//
// A thruster at body position (x, y) pushing along body direction angle a with force f gives
// X = f cos a, Y = f sin a, N = x f sin a - y f cos a. Default layout (the paper's code): two
// surge thrusters at y = -/+0.225 m and two sway thrusters at x = +/-0.45 m, f in [-6, 6] N:
// B = [[1, 1, 0, 0], [0, 0, 1, 1], [a/2, -a/2, b/2, -b/2]], a = 0.45, b = 0.90.
#pragma once

#include "berth/core/vessel_model.hpp"

#include <Eigen/Core>

#include <array>
#include <string>

namespace berth {

inline constexpr int kThrusterCount = 4;
using Thrusts = std::array<double, kThrusterCount>;

struct ThrusterSpec {
  std::string name;
  double x = 0.0, y = 0.0;       ///< position in base_link (m)
  double angle = 0.0;            ///< direction of positive thrust in base_link (rad)
  double f_min = -6.0, f_max = 6.0;  ///< force limits (N)
  double time_constant = 0.0;    ///< first-order lag (s); 0: thrust follows the command at once
  double rate_limit = 0.0;       ///< max |df/dt| (N/s); 0: unlimited
};

struct ThrusterLayout {
  std::array<ThrusterSpec, kThrusterCount> thrusters;

  /// The paper code's layout (see the file comment).
  static ThrusterLayout paperDefault();
  /// Berth's default vessel (the simulator's `thrusters.*` and the controller's
  /// `model.thrusters.*` defaults): the paper's layout and limits with a 0.05 s first-order lag
  /// and no rate limit. The paper's plant has no actuator dynamics; a short lag (a small
  /// brushless thruster spins up in ~0.1 s) keeps the plant honest without dominating a 0.1 s
  /// control period, and a rate limit on top of it would mostly hide the controller's own
  /// thrust smoothness.
  static ThrusterLayout vesselDefault();

  /// The 3x4 allocation matrix B.
  Eigen::Matrix<double, 3, kThrusterCount> allocationMatrix() const;
  /// tau = B f (no saturation applied).
  BodyForce toBodyForce(const Thrusts& f) const;
  /// Clamps each thrust to its limits; non-finite commands become 0.
  Thrusts saturate(const Thrusts& f) const;
  /// Advances the actual thrusts towards the (saturated) command over dt: lag (exact
  /// discretisation 1 - exp(-dt/T)), then the rate limit on the resulting change, so |df/dt|
  /// never exceeds rate_limit.
  void updateActual(Thrusts& actual, const Thrusts& command, double dt) const;
};

}  // namespace berth
