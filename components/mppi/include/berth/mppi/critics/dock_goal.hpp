// Dock goal cost (eq. 19). paper: w ||p - p_dock|| (unsquared, as the public code), always on.
// berth: only once the entrance latch is set (before it the path to the entry leads), a smooth
// pseudo-Huber distance so the pull does not jitter at the goal, plus a pull onto the berth axis.
#pragma once

#include "berth/mppi/critics/critic.hpp"

namespace berth::mppi {

class DockGoalCritic : public Critic {
 public:
  void initialize(params::Parameters& p, const std::string& prefix, Profile profile) override {
    const bool paper = profile == Profile::kPaper;
    enabled_ = p.declareBool(prefix + ".enabled", true, "use the dock goal cost");
    weight_ = float(p.declareDouble(prefix + ".weight", paper ? 1.0 : 3.0, 0, 1e6, "w_dock_goal per m"));
    only_latched_ = p.declareBool(prefix + ".only_after_entry", !paper, "active only once the entry was reached");
    smoothing_ = float(p.declareDouble(prefix + ".huber_delta", paper ? 0.0 : 0.1, 0, 10,
                                       "pseudo-Huber width (m); 0: plain distance"));
    axis_weight_ = float(p.declareDouble(prefix + ".axis_weight", paper ? 0.0 : 10.0, 0, 1e6,
                                         "weight on the squared offset from the berth axis (m^-2)"));
  }
  void score(const CriticData& d, Lane& costs) const override {
    if (only_latched_ && !d.dock.entrance_latched) return;
    if (smoothing_ > 0.0f) {
      costs += weight_ * ((d.dist_goal.square() + smoothing_ * smoothing_).sqrt() - smoothing_);
    } else {
      costs += weight_ * d.dist_goal;
    }
    if (axis_weight_ > 0.0f) costs += axis_weight_ * d.yd.square();
  }
  const char* name() const override { return "dock_goal"; }

 private:
  float weight_ = 1, smoothing_ = 0, axis_weight_ = 0;
  bool only_latched_ = false;
};

}  // namespace berth::mppi
