// Dock clearance cost (eq. 23): d_min is the distance from the hull to the detected wall segments
// (less half the wall thickness). paper: the four hull corners only, steps w*10 below d_crit and
// w*5 below d_warn. berth: corners to walls and wall end points to the hull rectangle (a wall tip
// can touch the hull side between two corners), a smooth quadratic barrier below d_safe and a
// large collision cost below d_contact.
#pragma once

#include "berth/mppi/critics/critic.hpp"

#include <algorithm>
#include <cmath>

namespace berth::mppi {

class ClearanceCritic : public Critic {
 public:
  void initialize(params::Parameters& p, const std::string& prefix, Profile profile) override {
    paper_ = profile == Profile::kPaper;
    enabled_ = p.declareBool(prefix + ".enabled", true, "use the dock clearance cost");
    weight_ = float(p.declareDouble(prefix + ".weight", paper_ ? 2.0 : 30.0, 0, 1e6, "w_dock_clear"));
    d_crit_ = float(p.declareDouble(prefix + ".critical_distance", 0.25, 0, 10, "paper: d_crit (m)"));
    d_warn_ = float(p.declareDouble(prefix + ".warning_distance", 0.5, 0, 10, "paper: d_warn (m)"));
    d_safe_ = float(p.declareDouble(prefix + ".safe_distance", 0.4, 0.01, 10, "berth: barrier starts here (m)"));
    d_contact_ = float(p.declareDouble(prefix + ".contact_distance", 0.05, 0, 10, "berth: counted as contact (m)"));
    w_collision_ = float(p.declareDouble(prefix + ".collision_weight", paper_ ? 0.0 : 1000.0, 0, 1e9,
                                         "berth: cost per step in contact"));
    half_thickness_ = float(p.declareDouble(prefix + ".wall_half_thickness", paper_ ? 0.0 : 0.05, 0, 1, "m"));
  }

  /// Distance from the hull to the nearest wall (m), for a packet. Walls farther than `beyond`
  /// from the hull in every lane (by the bound: centre to wall less the hull's circumradius) are
  /// left out: the distance is then still beyond `beyond` wherever they were the nearest.
  Lane hullDistance(const CriticData& d, float beyond = 1e30f) const {
    Lane best2 = Lane::Constant(1e12f);
    const float hl = d.half_length, hb = d.half_beam;
    const float lx[4] = {hl, hl, -hl, -hl}, ly[4] = {hb, -hb, -hb, hb};
    const float radius = std::hypot(hl, hb);
    int near[kMaxWalls];
    int n_near = 0;
    for (int w = 0; w < d.dock.wall_count; ++w) {
      const float ax = d.dock.ax[w], ay = d.dock.ay[w];
      const float ex = d.dock.bx[w] - ax, ey = d.dock.by[w] - ay;
      const float inv = 1.0f / std::max(ex * ex + ey * ey, 1e-12f);
      const Lane t = (((d.x - ax) * ex + (d.y - ay) * ey) * inv).max(0.0f).min(1.0f);
      const Lane c2 = (d.x - ax - t * ex).square() + (d.y - ay - t * ey).square();
      const float reach = beyond + half_thickness_ + radius;  // the result is less half the thickness
      if ((c2 > reach * reach).all()) continue;
      near[n_near++] = w;
    }
    for (int c = 0; c < 4; ++c) {
      const Lane px = d.x + d.cos_psi * lx[c] - d.sin_psi * ly[c];
      const Lane py = d.y + d.sin_psi * lx[c] + d.cos_psi * ly[c];
      for (int i = 0; i < n_near; ++i) {
        const int w = near[i];
        const float ax = d.dock.ax[w], ay = d.dock.ay[w];
        const float ex = d.dock.bx[w] - ax, ey = d.dock.by[w] - ay;
        const float inv = 1.0f / std::max(ex * ex + ey * ey, 1e-12f);
        const Lane t = (((px - ax) * ex + (py - ay) * ey) * inv).max(0.0f).min(1.0f);
        best2 = best2.min((px - ax - t * ex).square() + (py - ay - t * ey).square());
      }
    }
    Lane best = best2.sqrt();
    if (!paper_) {
      // Wall end points against the hull rectangle (body frame).
      for (int i = 0; i < n_near; ++i) {
        const int w = near[i];
        for (int e = 0; e < 2; ++e) {
          const float qx = e ? d.dock.bx[w] : d.dock.ax[w], qy = e ? d.dock.by[w] : d.dock.ay[w];
          const Lane dx = qx - d.x, dy = qy - d.y;
          const Lane bx = (d.cos_psi * dx + d.sin_psi * dy).abs() - hl;
          const Lane by = (-d.sin_psi * dx + d.cos_psi * dy).abs() - hb;
          const Lane out = (bx.max(0.0f).square() + by.max(0.0f).square()).sqrt() + bx.max(by).min(0.0f);
          best = best.min(out);
        }
      }
    }
    return best - half_thickness_;
  }

  void score(const CriticData& d, Lane& costs) const override {
    if (d.dock.wall_count == 0) return;
    // Cheap cull: no lane of the packet near the box around the dock's walls (dock frame) -> no
    // cost; not with obstacles beside the dock, which may lie anywhere.
    const Lane ox = (d.dock.box_xmin - d.xd).max(d.xd - d.dock.box_xmax).max(0.0f);
    const Lane oy = (d.yd.abs() - d.dock.box_ymax).max(0.0f);
    const float reach = std::hypot(d.half_length, d.half_beam) + std::max({d_safe_, d_warn_, d_crit_, d_contact_}) +
                        half_thickness_ + 0.05f;
    if (d.dock.wall_count == d.dock.dock_wall_count && ((ox.square() + oy.square()) > reach * reach).all()) return;
    // Walls more than the costs' reach from the hull cost nothing (0.01 m of margin for rounding).
    const float costs_beyond = std::max({d_safe_, d_warn_, d_crit_, d_contact_}) + 0.01f;
    const Lane dist = hullDistance(d, costs_beyond);
    if (paper_) {
      costs += weight_ * (dist < d_crit_).select(10.0f, (dist < d_warn_).select(Lane::Constant(5.0f), 0.0f));
      return;
    }
    costs += weight_ * (reluT(d_safe_ - dist) * (1.0f / d_safe_)).square();
    costs += (dist < d_contact_).select(Lane::Constant(w_collision_), 0.0f);
  }
  const char* name() const override { return "clearance"; }

 private:
  bool paper_ = false;
  float weight_ = 0, d_crit_ = 0.25f, d_warn_ = 0.5f, d_safe_ = 0.4f, d_contact_ = 0.05f, w_collision_ = 0;
  float half_thickness_ = 0;
};

}  // namespace berth::mppi
