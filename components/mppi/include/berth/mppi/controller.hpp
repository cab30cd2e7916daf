// The docking controller: MPPI towards a fresh dock estimate, a search/hold behaviour without
// one. Pure C++ (no DDS); a component main feeds it the state, the actual thrusts and the latest
// dock estimate once per control period and applies `thrusts`.
//
//   params::Parameters p("berth_mppi"); p.loadFile(defaultConfigFile(Profile::kBerth));
//   Controller c(controllerConfigFromParameters(p), vessel, layout);   p.finalize();
//   ControlResult r = c.compute(state, actual_thrusts, estimate, cycle++);
//
// Modes: docking (valid estimate not older than supervisor.max_estimate_age); otherwise search
// (hold position, turn at search_yaw_rate) — or hold (no turning) once the vessel is past the
// entry, where turning would hit the walls. Never drives towards a stale estimate. With no
// estimate but walls in view (one side wall seen from beside the dock is ambiguous), explore:
// drive to a vantage point beyond the nearer end of the longest wall, on the vessel's side of it,
// from where the open face or the back wall comes into view.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/mppi/models/control_result.hpp"
#include "berth/mppi/models/controller_config.hpp"
#include "berth/mppi/models/dock.hpp"
#include "berth/mppi/optimizer.hpp"
#include "berth/mppi/tools/deadband_compensator.hpp"
#include "berth/mppi/tools/disturbance_observer.hpp"
#include "berth/mppi/tools/explore_vantage.hpp"
#include "berth/mppi/tools/latency_compensator.hpp"
#include "berth/mppi/tools/state_filter.hpp"
#include "berth/mppi/tools/wave_predictor.hpp"
#include "berth/mppi/models/thruster_health.hpp"
#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>

namespace berth::mppi {

class Controller {
 public:
  Controller(ControllerConfig config, const VesselParams& vessel, const ThrusterLayout& layout,
             const Footprint& footprint = {});

  /// One control cycle. `cycle` keys the noise (use a counter: same inputs, same cycle, same result).
  ControlResult compute(const VesselState& state, const Thrusts& actual_thrust, const DockEstimate& dock,
                        std::uint64_t cycle);

  /// A new episode: back to how the constructor left it (the entrance latch, the warm start and
  /// the adapted temperature, the last command, the dock averaging, the disturbance estimate,
  /// the latency prediction, the explore choice); only the thruster health stays, set it with
  /// setThrusterHealth(). The same inputs after reset() give the same commands as a new
  /// Controller (tests/mppi/test_controller_reset.cpp).
  void reset();
  /// After a pause in which compute() was not called and the thrusters were stopped (an
  /// emergency stop): forgets the warm start and the last command (the next cycle starts from the
  /// actual thrust it is given) and what depends on consecutive cycles (disturbance observer,
  /// state filter, latency prediction); keeps the entrance latch, the dock averaging, the
  /// explore choice and the thruster health.
  void resume();

  /// The drives' health (e.g. from /thruster_status): a failed thruster is held at its stuck value
  /// in the rollouts, in the hold allocation and in the latency prediction. Kept across reset().
  void setThrusterHealth(const ThrusterHealth& health);
  const ThrusterHealth& thrusterHealth() const { return health_; }
  /// The state the last cycle optimised from: the measurement, or its prediction over the delays.
  const VesselState& predictedState() const { return predicted_; }

  bool entranceLatched() const { return latched_; }
  const DisturbanceObserver& disturbanceObserver() const { return observer_; }
  const WavePredictor& wavePredictor() const { return waves_; }
  const ControllerConfig& config() const { return config_; }
  const Optimizer& optimizer() const { return optimizer_; }

 private:
  /// The explore goal for the walls seen without a dock estimate; false when there are none.
  bool vantagePoint(const VesselState& s, const DockEstimate& seen, DockEstimate& goal);
  Thrusts holdCommand(const VesselState& state, double yaw_rate) const;
  /// Least-norm thrusts for a body force over the healthy thrusters (the failed ones' stuck thrust given).
  Thrusts allocate(const Eigen::Vector3d& tau, bool with_stuck) const;
  /// Feeds the change of the disturbance estimate forward into the warm start.
  void feedForwardDisturbance(double psi);  // (the change of slowDisturbance(), what the rollouts hold)

  Thrusts rateLimited(const Thrusts& command) const;
  /// Disturbance estimate and the state/thrust the rollouts start from (latency compensated).
  PredictedState prepare(const VesselState& measured, const Thrusts& actual_thrust, std::uint64_t cycle);
  /// The observer's last sample into the wave predictor (when enabled).
  void addWaveSample();
  /// The disturbance over [t, t + span] (the latency prediction): the observer's estimate, or the
  /// wave forecast at the middle.
  std::array<double, 3> disturbanceOver(double t, double span) const;
  /// What the rollouts hold over the horizon: the observer's estimate, or the wave predictor's mean.
  std::array<double, 3> slowDisturbance() const;
  /// Thrusts that cancel the forecast wave force (minus its mean) when the command acts.
  Thrusts waveFeedForward(double psi) const;
  void fillDocking(const VesselState& s, const Thrusts& actual, const DockEstimate& dock, std::uint64_t cycle,
                   ControlResult& res);

  ControllerConfig config_;
  VesselParams vessel_;
  ThrusterLayout layout_;
  Footprint footprint_;
  Optimizer optimizer_;
  DisturbanceObserver observer_;
  WavePredictor waves_;
  DeadbandCompensator deadband_;
  LatencyCompensator latency_;
  StateFilter filter_;
  DockFilter dock_filter_;
  std::uint64_t last_cycle_ = 0;
  bool latency_fresh_ = true;
  ThrusterHealth health_;
  VesselState predicted_{};
  double ff_fx_ = 0.0, ff_fy_ = 0.0, ff_n_ = 0.0;  ///< estimate already fed forward
  double cycle_time_ = 0.0;  ///< measurement time of the current cycle (s)
  Thrusts wave_ff_{};        ///< the wave feed-forward in the last command
  Thrusts planned_{};        ///< MPPI's own command of this cycle (without the feed-forward)
  bool has_planned_ = false;
  Thrusts prev_actual_{};
  bool latched_ = false;
  bool have_command_ = false;
  bool was_docking_ = false;
  bool was_exploring_ = false;
  ExploreVantage explore_;
  Thrusts last_command_{};
};

}  // namespace berth::mppi
