// EpisodeFiles: what an episode leaves in --out, gathered during the run and written at its end:
// trajectory.csv (a row per control step), result.json (the episode's metrics), world.json
// (walls, docks, footprint and start, for the plot), scan_points.csv (a scan every 5 s as
// world-frame points) and timing.json (wall time, mode, fault counts).
#pragma once

#include "berth/sim/simulator.hpp"
#include "fault_counts.hpp"

#include <string>
#include <vector>

namespace berth::sim_app {

/// What timing.json says beside the sim time.
struct RunTiming {
  double wall_s = 0.0;
  bool realtime = false;
  FaultCounts faults;
};

class EpisodeFiles {
 public:
  /// Starts trajectory.csv (its header); until then the file is written empty.
  void startTrajectory();
  void addTrajectoryRow(const sim::Simulator& sim) { sim.appendTrajectoryCsvRow(trajectory_csv_); }
  /// Keeps the scan `ranges` taken at the simulator's pose when 5 s have passed since the last.
  void addScanPointsIfDue(const sim::Simulator& sim, const std::vector<float>& ranges);

  /// Creates `dir` and writes the five files.
  void write(const std::string& dir, const sim::Simulator& sim, const Pose2& start, const RunTiming& timing) const;

 private:
  std::string trajectory_csv_, scan_points_csv_;
  double next_scan_points_t_ = 0.0;
};

}  // namespace berth::sim_app
