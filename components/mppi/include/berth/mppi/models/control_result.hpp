// What one control cycle returns.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/core/thrusters.hpp"

#include <vector>

namespace berth::mppi {

enum class ControlMode {
  kDocking,  ///< MPPI towards the dock estimate
  kSearch,   ///< no usable estimate: hold position and turn slowly to find the dock
  kHold,     ///< no usable estimate while in the berth: hold still, do not turn
  kExplore,  ///< no usable estimate, but walls seen: go to a vantage point beyond a wall's end
};
const char* toString(ControlMode m);

struct SampledTrajectory {
  std::vector<Pose2> poses;  ///< states after each step
  double cost = 0.0;
};

struct ControlResult {
  Thrusts thrusts{};  ///< command for the four thrusters (N), limits and rate limit respected
  ControlMode mode = ControlMode::kSearch;
  double best_cost = 0.0;      ///< lowest sample cost of the last iteration
  double lambda = 0.0;         ///< temperature used
  double ess_fraction = 0.0;   ///< effective sample size / K
  bool entrance_latched = false;
  std::vector<Pose2> optimal_trajectory;      ///< the new nominal sequence rolled out, T poses
  std::vector<SampledTrajectory> samples;     ///< a few sampled rollouts, for visualisation
  double compute_ms = 0.0;
};

}  // namespace berth::mppi
