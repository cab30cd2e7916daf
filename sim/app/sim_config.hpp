// The simulator component's configuration: its own parameters (control period, odometry rate,
// lockstep and real-time limits, fault injection), the step schedule they give against the
// physics step, and what the command line chooses (start pose, output folder, stepping mode).
#pragma once

#include "berth/core/cli.hpp"
#include "berth/core/geometry.hpp"
#include "berth/core/parameters.hpp"
#include "berth/sim/simulator.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace berth::sim_app {

inline constexpr const char* kNode = "berth_sim";

struct SimComponentConfig {
  double control_period = 0.1;
  double odom_rate_hz = 50.0;
  double lockstep_timeout_s = 2.0;
  double startup_timeout_s = 60.0;
  bool require_perception = true;
  int extra_readers = 0;  ///< readers of /scan and /odom besides the controller and perception (a recorder)
  double watchdog_s = 0.5;
  double linger_s = 1.0;
  double scan_drop_rate = 0.0;
  double max_future_s = 1.0;
  double diag_stale_s = 1.0;
};

/// Declares the component's keys (control.period, odom.rate_hz, lockstep.*, realtime.*,
/// linger_s, lidar.publish_drop_rate, diagnostics.stale_after_s) and reads them.
SimComponentConfig componentConfig(params::Parameters& p);

/// Physics steps per control step and per odometry message, control steps per scan.
struct StepSchedule {
  int steps_per_control = 10;
  int steps_per_odom = 2;
  int controls_per_scan = 2;
};

/// Throws params::ParameterError when control.period is not a multiple of physics.dt.
StepSchedule stepSchedule(const SimComponentConfig& cc, const sim::SimulatorConfig& sc);

/// One episode of a run: where it starts, its seed (every noise source, the realism draws) and
/// where its files go.
struct EpisodeSpec {
  Pose2 start{5.0, -5.0, 0.0};
  std::uint64_t seed = 0;
  std::string out_dir;  ///< empty: no files
  std::string label;    ///< for the log: "front seed 1000"
};

/// What the command line chose for this run.
struct SimLaunch {
  /// The episodes, run one after the other by the same process (--episodes FILE), or the one of
  /// --start / --scenario, --seed and --out. Never empty.
  std::vector<EpisodeSpec> episodes;
  bool batch = false;  ///< --episodes: each episode is announced on /episode before it starts
  bool realtime = false;
  double rate_factor = 1.0;  ///< real time: sim seconds per wall second
};

/// Registers --start, --scenario, --scenarios-file, --seed, --out, --episodes, --realtime,
/// --rate-factor.
void addSimOptions(cli::CommandLine& cl);

/// --seed overrides the parameter `seed` (call before the parameters are read).
void applySeedOption(const cli::CommandLine& cl, params::Parameters& p);

/// Reads --start or a draw from --scenario (with sc's seed, world and footprint), --out,
/// --realtime and --rate-factor, or the episode list of --episodes. Throws cli::UsageError on a
/// bad or contradictory option, naming the file and line of a bad episode line.
SimLaunch launchFromCommandLine(const cli::CommandLine& cl, const sim::SimulatorConfig& sc);

/// The episodes of an episode file: a line `SCENARIO SEED OUT_DIR` per episode (blank lines and
/// `#` comments skipped), each start drawn from the scenario region with the line's seed exactly
/// as `--scenario SCENARIO --seed SEED` draws it. Throws cli::UsageError naming file and line.
std::vector<EpisodeSpec> episodesFromFile(const std::string& path, const std::string& scenarios_file,
                                          const sim::SimulatorConfig& sc);

}  // namespace berth::sim_app
