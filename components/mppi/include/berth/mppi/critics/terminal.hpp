// Terminal cost c_T(x_T) (eq. 3), at the last step only. The paper's Table I has none (weights 0).
// berth, after the entry latch: squared position error, heading error 2(1 - cos) and squared
// velocities, so the vessel plans to stop *and stay* at the berth. Before the latch: the path
// length to the entry (a cost-to-go beyond the horizon).
#pragma once

#include "berth/mppi/critics/critic.hpp"
#include "berth/mppi/tools/dock_path.hpp"

namespace berth::mppi {

class TerminalCritic : public Critic {
 public:
  void initialize(params::Parameters& p, const std::string& prefix, Profile profile) override {
    const bool paper = profile == Profile::kPaper;
    enabled_ = p.declareBool(prefix + ".enabled", !paper, "use the terminal cost");
    w_pos_ = float(p.declareDouble(prefix + ".position_weight", 200.0, 0, 1e9, "per m^2 at the berth"));
    w_head_ = float(p.declareDouble(prefix + ".heading_weight", 200.0, 0, 1e9, "per 2(1-cos) at the berth"));
    w_vel_ = float(p.declareDouble(prefix + ".velocity_weight", 500.0, 0, 1e9, "per (m/s)^2 at the berth"));
    w_rate_ = float(p.declareDouble(prefix + ".yaw_rate_weight", 200.0, 0, 1e9, "per (rad/s)^2 at the berth"));
    w_path_ = float(p.declareDouble(prefix + ".path_weight", 20.0, 0, 1e9, "per m of path to the entry (approach)"));
    shape_.inflation = float(p.declareDouble(prefix + ".inflation", 1.2, 0, 10, "path margin around the dock (m)"));
  }
  void score(const CriticData& d, Lane& costs) const override {
    if (!d.terminal) return;
    if (d.dock.entrance_latched) {
      costs += w_pos_ * d.dist_goal.square() + w_head_ * 2.0f * (1.0f - d.cos_err) +
               w_vel_ * (d.u.square() + d.v.square()) + w_rate_ * d.r.square();
    } else {
      costs += w_path_ * dockPathDistance(d.dock, shape_, d.xd, d.yd);
    }
  }
  const char* name() const override { return "terminal"; }

 private:
  float w_pos_ = 0, w_head_ = 0, w_vel_ = 0, w_rate_ = 0, w_path_ = 0;
  DockPathShape shape_;
};

}  // namespace berth::mppi
