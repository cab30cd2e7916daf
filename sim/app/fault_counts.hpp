// FaultCounts: the run's fault counters, as /diagnostics, timing.json and the final log line
// report them.
#pragma once

#include <cstdint>

namespace berth::sim_app {

struct FaultCounts {
  std::uint64_t missed_deadlines = 0;
  std::uint64_t late_commands = 0;
  std::uint64_t dropped_scans = 0;
  std::uint64_t rejected_commands = 0;
  std::uint64_t clamped_commands = 0;
};

}  // namespace berth::sim_app
