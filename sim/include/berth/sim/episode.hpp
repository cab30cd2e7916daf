// EpisodeMonitor: judges one docking episode from the true state, step by step, and collects
// its metrics.
//
// Outcomes: running -> docked (every tolerance held continuously for hold_time, no contact),
// collision (any contact, at once), timeout (max_time without docking) or aborted (from outside).
// Once finished, update() changes nothing. Position error is the vessel centre to the dock
// centre; heading error is against the dock's orientation.
//
// Metric definitions (names as in the paper's code where they fit):
//  total_time         time the successful hold began (time to dock); sim time otherwise
//  path_length        sum of |dp| over physics steps
//  path_efficiency    |p_end - p_start| / path_length (null for no motion)
//  mean_jerk          mean |d a / dt| of the body linear velocity (u, v), finite differences
//  lateral_deviation  max |offset| from the berth axis (the line entry point -> dock centre)
//                     while the vessel centre is between the entry point and the back wall; 0
//                     if it never got there. Measures how straight the final approach was.
//  velocity_stability std of speed over the last hold_time seconds of the episode
//  time_in_warning    time with clearance in [critical, warning); time_in_critical: < critical
//  control_effort     integral of sum f_i^2 dt over the ACTUAL thrusts (N^2 s)
//  thrust_smoothness  mean over control steps and thrusters of |f_cmd(k) - f_cmd(k-1)| (N);
//                     a control step is whatever the caller reports through recordControlStep()
//  seed_success       the paper code's test on the final state (0.3 m, 15 deg, 0.1 m/s, 0.1 rad/s)
#pragma once

#include "berth/sim/collision.hpp"
#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"
#include "berth/sim/world.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace berth::sim {

enum class EpisodeOutcome { running, docked, collision, timeout, aborted };
const char* toString(EpisodeOutcome o);

struct DockingTolerances {
  double position = 0.10;     ///< m
  double heading_deg = 2.0;   ///< deg
  double speed = 0.02;        ///< m/s
  double yaw_rate = 0.02;     ///< rad/s
};

struct EpisodeConfig {
  DockingTolerances docked;
  /// The paper code's success test, reported as seed_success (not used to end an episode).
  DockingTolerances seed_success{0.3, 15.0, 0.1, 0.1};
  double hold_time = 10.0;    ///< s
  double max_time = 180.0;    ///< s
  ClearanceZones zones;
};

/// The perception's choice of berth as it changed during the episode (berth survey mode): from
/// sim time `t` on it steered for `berth` (its id, B<n>; "" for none), for `reason`.
struct TargetChange {
  double t = 0.0;
  std::string berth, reason;
};

struct EpisodeMetrics {
  EpisodeOutcome outcome = EpisodeOutcome::running;
  std::string abort_reason;
  std::string berth;  ///< the berth judged, when the episode judges any of several (judgeAnyOf)
  double sim_time = 0.0;
  double position_error = 0.0, angle_error_deg = 0.0, final_speed = 0.0, final_yaw_rate = 0.0;
  double total_time = 0.0;
  double path_length = 0.0, path_efficiency = 0.0;
  double mean_jerk = 0.0, lateral_deviation = 0.0, velocity_stability = 0.0;
  double min_clearance = 0.0, time_in_warning = 0.0, time_in_critical = 0.0;
  double control_effort = 0.0, thrust_smoothness = 0.0;
  bool seed_success = false;
  double estop_time = 0.0;  ///< sim time (s) the emergency stop held the thrusters at zero (set by the component)
  std::int64_t missed_deadlines = 0;
  std::vector<TargetChange> targets;  ///< the perception's choices in order (noteTarget)

  /// One JSON object, fixed precision (identical metrics -> identical bytes), non-finite -> null.
  std::string toJson() const;
};

class EpisodeMonitor {
 public:
  EpisodeMonitor(const EpisodeConfig& config, const DockSpec& dock, double physics_dt);

  /// Starts a new episode at time t0 (allocates the speed window; nothing allocates after).
  void reset(const VesselState& start, double t0 = 0.0);
  /// One physics step ended at time t with the true state, the actual thrusts and the clearance.
  void update(double t, const VesselState& s, const Thrusts& actual, double clearance, bool contact);
  /// A new command from the controller (for thrust_smoothness).
  void recordControlStep(const Thrusts& command);
  void abort(const std::string& reason);
  /// Judges the episode by whichever of `docks` (ids in `ids`) is nearest the vessel at each step
  /// (world.target=any_free: docked in any free slip); empty: the dock given at construction.
  void judgeAnyOf(std::vector<DockSpec> docks, std::vector<std::string> ids);
  void setMissedDeadlines(std::int64_t n) { missed_deadlines_ = n; }
  void setEstopTime(double seconds) { estop_time_ = seconds; }
  /// The perception chose `berth` for `reason` at time t; kept when either differs from the last
  /// choice (allocates then, which is rare: a choice changes a few times an episode at most).
  void noteTarget(double t, const std::string& berth, const std::string& reason);
  std::size_t targetCount() const { return targets_.size(); }

  EpisodeOutcome outcome() const { return outcome_; }
  bool finished() const { return outcome_ != EpisodeOutcome::running; }
  /// Docking errors of a state against the dock: position (m), |heading| (rad).
  double positionError(const VesselState& s) const;
  double headingError(const VesselState& s) const;
  bool withinTolerances(const VesselState& s, const DockingTolerances& tol) const;
  /// Time the current continuous in-tolerance hold began, negative when not holding.
  double holdStart() const { return hold_start_; }
  EpisodeMetrics metrics() const;
  const EpisodeConfig& config() const { return config_; }

 private:
  EpisodeConfig config_;
  DockSpec dock_;
  std::vector<DockSpec> candidates_;
  std::vector<std::string> candidate_ids_;
  std::size_t judged_ = 0;
  double dt_;
  EpisodeOutcome outcome_ = EpisodeOutcome::running;
  std::string abort_reason_;
  double t0_ = 0.0, t_ = 0.0, hold_start_ = -1.0, docked_time_ = -1.0;
  VesselState start_{}, last_{};
  double path_length_ = 0.0, lateral_dev_ = 0.0;
  double prev_au_ = 0.0, prev_av_ = 0.0, jerk_sum_ = 0.0;
  std::int64_t steps_ = 0, jerk_samples_ = 0;
  double min_clearance_ = 0.0, time_warning_ = 0.0, time_critical_ = 0.0, effort_ = 0.0;
  Thrusts last_command_{};
  bool have_command_ = false;
  double smooth_sum_ = 0.0;
  std::int64_t smooth_samples_ = 0, missed_deadlines_ = 0;
  double estop_time_ = 0.0;
  std::vector<TargetChange> targets_;
  std::vector<double> speed_window_;  // ring buffer over the last hold_time
  std::size_t speed_next_ = 0, speed_count_ = 0;
};

}  // namespace berth::sim
