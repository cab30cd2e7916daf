// Dock heading cost (eq. 21). paper: w theta_err^2 while d > d_th, theta_err the angle between the
// heading and the bearing to the dock centre. berth: on the approach, align with the dock's
// orientation as the entry comes near (weight ramps from 0 at ramp_far to w at ramp_near from
// the entry), 2(1 - cos) so it is smooth and bounded; off once the entry is latched (the
// orientation term takes over).
#pragma once

#include "berth/mppi/critics/critic.hpp"

namespace berth::mppi {

class DockHeadingCritic : public Critic {
 public:
  void initialize(params::Parameters& p, const std::string& prefix, Profile profile) override {
    paper_ = profile == Profile::kPaper;
    enabled_ = p.declareBool(prefix + ".enabled", true, "use the dock heading cost");
    weight_ = float(p.declareDouble(prefix + ".weight", paper_ ? 3.0 : 10.0, 0, 1e6, "w_dock_heading per rad^2"));
    d_th_ = float(p.declareDouble(prefix + ".distance_threshold", 0.5, 0, 1e3, "paper: active beyond d_th (m)"));
    far_ = float(p.declareDouble(prefix + ".ramp_far", 3.0, 0, 1e3, "berth: no weight beyond this distance to the entry (m)"));
    near_ = float(p.declareDouble(prefix + ".ramp_near", 1.0, 0, 1e3, "berth: full weight within this distance (m)"));
    far_alongside_ = float(p.declareDouble(prefix + ".alongside_ramp_far", 10.0, 0, 1e3,
                                           "berth, alongside a quay: no weight beyond this distance to the entry (m)"));
    near_alongside_ = float(p.declareDouble(prefix + ".alongside_ramp_near", 2.0, 0, 1e3,
                                            "berth, alongside a quay: full weight within this distance (m)"));
  }
  void score(const CriticData& d, Lane& costs) const override {
    if (paper_) {
      const Lane dx = d.dock.cx - d.x, dy = d.dock.cy - d.y;
      // angle between heading and bearing: atan2(h x b, h . b)
      const Lane err = atan2Lanes(d.cos_psi * dy - d.sin_psi * dx, d.cos_psi * dx + d.sin_psi * dy);
      costs += (d.dist_goal > d_th_).select(weight_ * err.square(), 0.0f);
      return;
    }
    if (d.dock.entrance_latched) return;
    // Alongside, the vessel comes in sideways: it turns along the quay well before the entry (with
    // the slip's ramp it reached the entry heading for the quay and stalled there).
    const float far = d.dock.alongside ? far_alongside_ : far_, near = d.dock.alongside ? near_alongside_ : near_;
    const Lane ramp = ((far - d.dist_entry) * (1.0f / std::max(far - near, 1e-3f))).max(0.0f).min(1.0f);
    costs += weight_ * ramp * 2.0f * (1.0f - d.cos_err);
  }
  const char* name() const override { return "dock_heading"; }

 private:
  bool paper_ = false;
  float weight_ = 0, d_th_ = 0.5f, far_ = 3, near_ = 1, far_alongside_ = 10, near_alongside_ = 2;
};

}  // namespace berth::mppi
