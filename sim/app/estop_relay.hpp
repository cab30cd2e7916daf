// EstopRelay: the simulator's emergency-stop relay. Like a relay in the thrusters' power supply
// it acts after the controller: while /estop is engaged the simulator applies zero thrust
// command whatever /cmd_thrust says, so a stuck or rogue controller is stopped too (the
// thrusters' lag still spins them down, as real propellers would). The loop asks it once per
// interval it integrates; it logs each change once and sums the engaged sim time (result.json
// `estop_time`).
#pragma once

#include "berth/common/dds.hpp"
#include "berth/core/log.hpp"
#include "sim_config.hpp"

#include <cstdint>

namespace berth::sim_app {

class EstopRelay {
 public:
  /// Over the next `dt` of sim time from t, with /estop `engaged`: whether the thrust is cut.
  bool cut(bool engaged, double t, double dt) {
    if (engaged != cut_) {
      cut_ = engaged;
      if (engaged) {
        ++engagements_;
        since_ = t;
        dds::logLine(kNode, "WARN",
                     "e-stop engaged at t = " + formatFixed(t, 2) +
                         " s (/estop: true): zero thrust applied, whatever /cmd_thrust says");
      } else {
        dds::logLine(kNode, "INFO",
                     "e-stop released at t = " + formatFixed(t, 2) + " s after " + formatFixed(t - since_, 2) +
                         " s: /cmd_thrust applies again");
      }
    }
    if (cut_) time_ += dt;
    return cut_;
  }
  bool engaged() const { return cut_; }
  /// Sim time (s) the thrusters were cut.
  double engagedTime() const { return time_; }
  std::uint64_t engagements() const { return engagements_; }

 private:
  bool cut_ = false;
  double since_ = 0.0, time_ = 0.0;
  std::uint64_t engagements_ = 0;
};

}  // namespace berth::sim_app
