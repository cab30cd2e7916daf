// Velocity cost (eq. 20): w_back ReLU(-u) + w_lat v^2 + w_rot r^2 + speed term.
// paper: w_max_speed (||v|| - v_max)^2 — which also penalises going slower than v_max (the
// residual speed the paper reports). berth: a hinge, w_max_speed ReLU(||v|| - v_max(d))^2, with a
// limit falling from v_far (d >= far_distance) to v_near at the berth.
#pragma once

#include "berth/mppi/critics/critic.hpp"

namespace berth::mppi {

class VelocityCritic : public Critic {
 public:
  void initialize(params::Parameters& p, const std::string& prefix, Profile profile) override {
    const bool paper = profile == Profile::kPaper;
    enabled_ = p.declareBool(prefix + ".enabled", true, "use the velocity cost");
    w_back_ = float(p.declareDouble(prefix + ".back_weight", paper ? 0.08 : 0.5, 0, 1e6, "w_back per m/s astern"));
    w_lat_ = float(p.declareDouble(prefix + ".lateral_weight", paper ? 1.0 : 1.0, 0, 1e6, "w_lat per (m/s)^2"));
    w_rot_ = float(p.declareDouble(prefix + ".rotation_weight", paper ? 10.0 : 5.0, 0, 1e6, "w_rot per (rad/s)^2"));
    w_speed_ = float(p.declareDouble(prefix + ".max_speed_weight", paper ? 5.0 : 200.0, 0, 1e6, "w_max_speed"));
    hinge_ = p.declareBool(prefix + ".hinge", !paper, "penalise only speed above the limit");
    v_far_ = float(p.declareDouble(prefix + ".max_speed", paper ? 0.3 : 0.4, 0, 10, "v_max far from the berth (m/s)"));
    v_near_ = float(p.declareDouble(prefix + ".max_speed_near", paper ? 0.3 : 0.05, 0, 10, "v_max at the berth (m/s)"));
    d_far_ = float(p.declareDouble(prefix + ".far_distance", 5.0, 0.01, 1e3, "distance where v_max reaches max_speed (m)"));
    d_near_ = float(p.declareDouble(prefix + ".near_distance", 0.3, 0, 1e3, "distance where v_max reaches max_speed_near (m)"));
  }
  void score(const CriticData& d, Lane& costs) const override {
    const Lane speed = (d.u.square() + d.v.square()).sqrt();
    costs += w_back_ * reluT(-d.u) + w_lat_ * d.v.square() + w_rot_ * d.r.square();
    if (hinge_) {
      const Lane t = ((d.dist_goal - d_near_) * (1.0f / std::max(d_far_ - d_near_, 1e-3f))).max(0.0f).min(1.0f);
      const Lane vmax = v_near_ + (v_far_ - v_near_) * t;
      costs += w_speed_ * reluT(speed - vmax).square();
    } else {
      costs += w_speed_ * (speed - v_far_).square();
    }
  }
  const char* name() const override { return "velocity"; }

 private:
  float w_back_ = 0, w_lat_ = 0, w_rot_ = 0, w_speed_ = 0, v_far_ = 0.3f, v_near_ = 0.3f, d_far_ = 5, d_near_ = 0.3f;
  bool hinge_ = false;
};

}  // namespace berth::mppi
