// Runs one docking episode with the real component processes over DDS on a leased domain and
// returns what the simulator wrote. Shared by the perception, MPPI and end-to-end tests.
#pragma once

#include "process_harness.hpp"

#include <map>
#include <string>
#include <vector>

namespace berth::testing {

struct DockingRun {
  int sim_exit = -1;
  std::string out_dir;
  std::string result_json, trajectory_csv, sim_log, mppi_log, perception_log;
  /// Numbers and strings of result.json (flat object), e.g. num("position_error").
  double num(const std::string& key) const;
  std::string str(const std::string& key) const;
};

struct DockingOptions {
  std::vector<std::string> sim_args;         ///< e.g. {"--scenario", "front", "--seed", "3"}
  std::vector<std::string> mppi_args;        ///< extra berth_mppi flags
  std::vector<std::string> perception_args;  ///< extra berth_perception flags
  bool with_perception = true;               ///< false: MPPI runs with --true-dock (test mode)
  bool with_mppi = true;
  int timeout_s = 900;  // wall s; an ASan build runs the pipeline about 4x slower
};

DockingRun runDocking(const std::string& name, const DockingOptions& opts);

}  // namespace berth::testing
