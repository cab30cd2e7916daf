// Dock orientation cost (eq. 22). paper: w (psi - psi_dock)^2 (wrapped) while d < d_th.
// berth: on for the whole inward phase (after the entry latch), w 2(1 - cos(psi - psi_dock)) —
// equal to the squared error near zero, smooth and without a wrap discontinuity.
#pragma once

#include "berth/mppi/critics/critic.hpp"

namespace berth::mppi {

class DockOrientationCritic : public Critic {
 public:
  void initialize(params::Parameters& p, const std::string& prefix, Profile profile) override {
    paper_ = profile == Profile::kPaper;
    enabled_ = p.declareBool(prefix + ".enabled", true, "use the dock orientation cost");
    weight_ = float(p.declareDouble(prefix + ".weight", paper_ ? 1.0 : 30.0, 0, 1e6, "w_goal_ori per rad^2"));
    d_th_ = float(p.declareDouble(prefix + ".distance_threshold", 0.5, 0, 1e3, "paper: active within d_th (m)"));
  }
  void score(const CriticData& d, Lane& costs) const override {
    if (paper_) {
      const Lane err = angleFromCosSin(d.cos_err, d.sin_err);
      costs += (d.dist_goal < d_th_).select(weight_ * err.square(), 0.0f);
      return;
    }
    if (!d.dock.entrance_latched) return;
    costs += weight_ * 2.0f * (1.0f - d.cos_err);
  }
  const char* name() const override { return "dock_orientation"; }

 private:
  bool paper_ = false;
  float weight_ = 0, d_th_ = 0.5f;
};

}  // namespace berth::mppi
