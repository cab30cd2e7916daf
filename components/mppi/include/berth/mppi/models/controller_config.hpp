// Settings of the MPPI controller, read from the `berth_mppi` parameter file. Two profiles:
// `paper` reproduces the published controller (Table I), `berth` (default) is the improved one
// (see docs/controller.md). The profile picks defaults and cost formulas; every value can be
// overridden per key.
#pragma once

#include "berth/core/parameters.hpp"
#include "berth/mppi/tools/latency_compensator.hpp"
#include "berth/mppi/tools/state_filter.hpp"
#include "berth/mppi/tools/wave_predictor.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace berth::mppi {

class Critic;
enum class Profile { kBerth, kPaper };

struct OptimizerSettings {
  int samples = 2048;             ///< K
  int horizon = 64;               ///< T steps
  double dt = 0.1;                ///< s per step (= control period)
  int iterations = 1;             ///< MPPI updates per cycle
  int threads = 1;                ///< rollout threads (caller's thread included)
  std::uint64_t seed = 1;         ///< noise key
  double lambda = 0.1;            ///< temperature (start value when adaptive)
  bool adaptive_lambda = true;    ///< choose lambda each cycle for a target ESS
  double target_ess_fraction = 0.05;
  double lambda_min = 1e-3, lambda_max = 1e3;
  std::array<double, 4> noise_std{2.0, 2.0, 2.0, 2.0};  ///< per thruster (N)
  double noise_min_scale = 1.0;      ///< noise factor at the berth (1: constant noise)
  double noise_scale_distance = 1.0; ///< distance to the berth where the factor starts falling (m)
  double control_cost_gamma = 0.0;   ///< gamma in gamma u^T Sigma^-1 eps
  int nominal_samples = 1;           ///< samples kept at the nominal sequence
  int zero_samples = 1;              ///< samples kept at zero thrust
  double thrust_rate_limit = 0.0;    ///< N/s on the command sequence (0: unlimited)
  bool smoothing = false;            ///< Savitzky-Golay on the updated sequence
  int smoothing_window = 9;
  int smoothing_order = 2;
  int visualization_samples = 16;    ///< sampled trajectories returned per cycle
};

struct SupervisorSettings {
  double max_estimate_age = 1.0;   ///< s; older estimates are not driven to
  double search_yaw_rate = 0.15;   ///< rad/s while searching
  bool explore = true;             ///< without an estimate, go look around the end of an observed wall
  double explore_along = 2.5;      ///< vantage point: this far beyond the wall's end (m) ...
  double explore_out = 2.0;        ///< ... and this far out from the wall line, on the vessel's side (m)
  double explore_reached = 0.6;    ///< vantage reached within (m): try the other end next
  /// Two walls seen that could be a U's side walls: the vantage on their mid-line beyond an end
  /// (where a slip of unknown size shows whole) instead of beside the longest wall's end.
  bool explore_axis = false;
  bool disturbance_observer = true;      ///< estimate current/wind and feed it to the rollouts
  double observer_time_constant = 1.0;   ///< s
  double observer_max_force = 5.0;       ///< N
  bool observer_feedforward = false;     ///< shift the warm start by the allocation of each change of the estimate
  double hold_gain_surge = 20.0;   ///< N per m/s
  double hold_gain_sway = 30.0;    ///< N per m/s
  double hold_gain_yaw = 4.0;      ///< N m per rad/s
  double latch_radius = 0.5;       ///< m: entry reached
  double latch_heading = 3.14159;  ///< rad: also needs this alignment (paper: any)
};

struct ControllerConfig {
  Profile profile = Profile::kBerth;
  OptimizerSettings optimizer;
  SupervisorSettings supervisor;
  LatencySettings latency;
  StateFilterSettings filter;  ///< navigation and dock-estimate filtering (off by default)
  WavePredictorSettings waves; ///< forecast of a periodic disturbance over the horizon (off by default)
  double deadband = 0.0;       ///< N, the drives' dead-band the commands are rounded for (0: none)
  std::vector<std::shared_ptr<const Critic>> critics;  ///< initialised, read-only cost terms
};

/// Declares and reads every controller key (`profile`, `mppi.*`, `supervisor.*`,
/// `critics.<name>.*`) and builds the cost terms. Does not call finalize().
ControllerConfig controllerConfigFromParameters(params::Parameters& p);

/// The default file of a profile: `<BERTH_CONFIG_DIR>/berth_mppi.yaml` or `berth_mppi_paper.yaml`.
std::string defaultConfigFile(Profile profile);

}  // namespace berth::mppi
