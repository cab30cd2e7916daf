// Disturbance observer: estimates the external force (current, wind, waves) the rollout model
// lacks, from what the model predicted over the last control period and what the odometry then
// showed. The estimate is fed to the rollouts as a world-frame force and a yaw moment, which
// gives MPPI the integral action it otherwise lacks: without it a steady current leaves a
// steady-state offset at the berth.
//
//   tau_residual = M (nu_measured - nu_predicted) / dt          (body frame)
//   estimate    += (dt / time_constant) * R(psi) tau_residual    (world frame, clamped)
//
// The prediction integrates the one vessel model (berth::vesselStepRk4) with the thrust
// the controller believes was applied plus the current estimate.
#pragma once

#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"

#include <array>

namespace berth::mppi {

struct DisturbanceObserverSettings {
  bool enabled = true;
  double time_constant = 2.0;  ///< s, low-pass of the estimate
  double max_force = 5.0;      ///< N, clamp of |(Fx, Fy)|
  double max_moment = 2.0;     ///< N m, clamp of |N|
  double substeps = 10;        ///< RK4 steps per control period in the prediction
};

class DisturbanceObserver {
 public:
  DisturbanceObserver(DisturbanceObserverSettings s, const VesselParams& vessel, const ThrusterLayout& layout);

  /// A new odometry state `now`, `dt` after the previous one; `thrust_before` / `thrust_now` are
  /// the actual thrusts believed at the start and the end of the period (their mean is used).
  void update(const VesselState& now, const Thrusts& thrust_before, const Thrusts& thrust_now,
              double dt);
  void reset();

  double fx() const { return fx_; }  ///< world frame, N
  double fy() const { return fy_; }  ///< world frame, N
  double n() const { return n_; }    ///< yaw moment, N m
  /// The unfiltered force of the last period (world Fx, Fy, N): what the wave predictor fits.
  /// Valid after the second update() since reset().
  bool hasSample() const { return have_sample_; }
  const std::array<double, 3>& lastSample() const { return sample_; }

 private:
  DisturbanceObserverSettings s_;
  VesselParams vessel_;
  ThrusterLayout layout_;
  bool have_prev_ = false;
  VesselState prev_{};
  double fx_ = 0.0, fy_ = 0.0, n_ = 0.0;
  bool have_sample_ = false;
  std::array<double, 3> sample_{};
};

}  // namespace berth::mppi
