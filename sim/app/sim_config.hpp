// The simulator component's configuration: its own parameters (control period, odometry rate,
// lockstep and real-time limits, fault injection), the step schedule they give against the
// physics step, and what the command line chooses (start pose, output folder, stepping mode).
#pragma once

#include "berth/core/cli.hpp"
#include "berth/core/geometry.hpp"
#include "berth/core/parameters.hpp"
#include "berth/sim/simulator.hpp"

#include <string>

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

/// What the command line chose for this run.
struct SimLaunch {
  Pose2 start{5.0, -5.0, 0.0};
  std::string out_dir;  ///< empty: no files
  bool realtime = false;
  double rate_factor = 1.0;  ///< real time: sim seconds per wall second
};

/// Registers --start, --scenario, --scenarios-file, --seed, --out, --realtime, --rate-factor.
void addSimOptions(cli::CommandLine& cl);

/// --seed overrides the parameter `seed` (call before the parameters are read).
void applySeedOption(const cli::CommandLine& cl, params::Parameters& p);

/// Reads --start or a draw from --scenario (with sc's seed, world and footprint), --out,
/// --realtime and --rate-factor. Throws cli::UsageError on a bad or contradictory option.
SimLaunch launchFromCommandLine(const cli::CommandLine& cl, const sim::SimulatorConfig& sc);

}  // namespace berth::sim_app
