// SimNode: the simulator component's stepping loop. Lockstep: sim time advances a control step
// once the controller (and, at scan steps, the perception) answered; real time: sim time follows
// the wall clock and stale, late or future commands give zero thrust. Either way an engaged
// /estop cuts the thrust to zero whatever the command (estop_relay.hpp). Publishes through
// SimTopics, gathers the EpisodeFiles, and at the end writes them and logs the outcome.
#pragma once

#include "berth/core/log.hpp"
#include "berth/sim/simulator.hpp"
#include "command_inbox.hpp"
#include "episode_files.hpp"
#include "estop_relay.hpp"
#include "sim_config.hpp"
#include "sim_topics.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <random>
#include <vector>

namespace berth::sim_app {

class SimNode {
 public:
  /// Sets up every topic; throws params::ParameterError when control.period is not a multiple
  /// of physics.dt.
  SimNode(int domain, sim::SimulatorConfig sc, SimComponentConfig cc, SimLaunch launch);

  /// Runs the episode (or the episodes of --episodes, one after the other) to its end or a
  /// shutdown signal; returns the exit code.
  int run();

 private:
  using Clock = std::chrono::steady_clock;

  bool waitForPeers();
  /// True while the episode runs; a shutdown request aborts it.
  bool episodeGoesOn();
  int runLockstep();
  int runRealtime();
  /// Advances one control period under `cmd`, publishing odometry at its rate in between.
  void advanceControlPeriod(const Thrusts& cmd);
  /// Real time: the thrust to apply now; zero (with the miss counted) without a current command,
  /// zero while `stopped` (the e-stop; the command is judged all the same).
  Thrusts realtimeThrust(std::uint64_t& last_recorded_step, bool stopped);
  /// The e-stop relay over the next `dt` of sim time: whether the thrust is cut (logs, counts and
  /// reports a change).
  bool estopCuts(double dt);
  /// Every 10 s of sim time a progress line (lockstep adds the heading error).
  void logProgress(double& next_progress_t) const;
  /// Sets up episode `e` exactly as a fresh process with its seed starts it.
  void beginEpisode(const EpisodeSpec& e);
  /// Publishes the episode's last /episode, writes its files and logs its outcome (`last`: the
  /// diagnostics stop first, as the process ends).
  void endEpisode(const EpisodeSpec& e, bool last);
  /// Keeps the final /episode published for linger_s, returns rc.
  int finish(int rc);

  /// /clock and the odometry due now; notes a sample on the control grid (the controller answers
  /// those) in cmd_pending_ / pending_step_.
  void publishOdomAndClock();
  /// Whether a scan is due now; with LiDAR realism its stamp (the first ray's time, latency
  /// earlier) in `stamp`.
  bool scanDue(bool at_control_step, double& stamp);
  /// Lockstep: the thrust for this control step (waits for the answer to a new odometry sample
  /// on the control grid; without one the last command holds).
  Thrusts lockstepCommand();
  /// Scans (at `stamp` with LiDAR realism), publishes unless the fault injection drops it;
  /// returns the scan's stamp.
  double publishScan(double stamp);
  /// A warning when the realism delays make the lockstep peers wait for wall-clock timeouts.
  void warnAboutLockstepDelays() const;
  void publishEpisode();
  /// Keeps the perception's berth choice in the episode (result.json "targets", /episode) and
  /// logs it when it changed.
  void noteTarget();
  FaultCounts faultCounts() const;
  void updateDiagnostics();

  sim::Simulator sim_;
  SimComponentConfig cc_;
  SimLaunch launch_;
  std::atomic<double> sim_time_{0.0};  ///< the loop's sim time, for the listener threads
  CommandInbox inbox_;
  SimTopics topics_;
  StepSchedule schedule_;  ///< declared after topics_: checked once the DDS side is set up, as at start-up
  EpisodeFiles files_;
  std::vector<float> ranges_;
  std::vector<sim::NavSample> nav_due_;
  bool cmd_pending_ = false;
  std::uint64_t pending_step_ = 0;
  Thrusts held_cmd_{};
  double next_scan_stamp_ = 0.0;  ///< LiDAR realism: the stamp of the next scan
  // Fault injection (lidar.publish_drop_rate), seeded: the same seed drops the same scans.
  std::mt19937_64 drop_rng_{0};
  std::uniform_real_distribution<double> drop_dist_{0.0, 1.0};
  bool last_scan_dropped_ = false;
  EstopRelay estop_;
  RateLimitedWarning late_cmd_warning_, future_cmd_warning_;
  std::atomic<std::uint64_t> missed_{0}, late_commands_{0}, dropped_scans_{0};
  std::uint64_t control_step_ = 0;
  Clock::time_point wall_start_ = Clock::now();
};

}  // namespace berth::sim_app
