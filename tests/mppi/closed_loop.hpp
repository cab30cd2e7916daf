// Closed-loop harness for the MPPI library alone: the vessel integrated with the one model at
// 0.01 s, thrusters through ThrusterLayout::updateActual, the controller at 0.1 s with the true
// dock pose. Contact is checked independently of the controller (hull polygon vs wall rectangles).
#pragma once

#include "berth/mppi/controller.hpp"

#include "berth/core/parameters.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace berth::mppi::loop {

inline DockEstimate defaultDock() {
  DockEstimate d;
  d.valid = true;
  d.dock = {10.0, -5.0, 0.0};
  d.entry = {8.0, -5.0};
  d.walls = {{{8.0, -3.25}, {12.0, -3.25}}, {{8.0, -6.75}, {12.0, -6.75}}, {{12.0, -6.75}, {12.0, -3.25}}};
  return d;
}

/// True when the hull (rectangle at pose) overlaps a wall rectangle (segment with thickness).
inline bool hullTouchesWalls(const Pose2& pose, const Footprint& fp, const std::vector<Segment>& walls,
                             double thickness = 0.1) {
  const auto corners = fp.corners(pose);
  for (const auto& w : walls) {
    const Vec2 d = (w.b - w.a).normalized();
    const Vec2 n(-d.y(), d.x());
    const double len = (w.b - w.a).norm();
    const Vec2 wc[4] = {w.a + n * thickness / 2, w.b + n * thickness / 2, w.b - n * thickness / 2,
                        w.a - n * thickness / 2};
    // Separating axis test on the 4 edge normals of the two rectangles.
    const Vec2 axes[4] = {d, n, Vec2(std::cos(pose.psi), std::sin(pose.psi)), Vec2(-std::sin(pose.psi), std::cos(pose.psi))};
    bool separated = false;
    for (const Vec2& ax : axes) {
      double a0 = 1e18, a1 = -1e18, b0 = 1e18, b1 = -1e18;
      for (const auto& c : corners) a0 = std::min(a0, c.dot(ax)), a1 = std::max(a1, c.dot(ax));
      for (const auto& c : wc) b0 = std::min(b0, c.dot(ax)), b1 = std::max(b1, c.dot(ax));
      if (a1 < b0 || b1 < a0) {
        separated = true;
        break;
      }
    }
    (void)len;
    if (!separated) return true;
  }
  return false;
}

struct RunResult {
  bool contact = false;
  double pos_err = 0, head_err_deg = 0, speed = 0, yaw_rate = 0;
  double max_pos_err_hold = 0, max_head_err_hold_deg = 0, max_speed_hold = 0;  ///< over the final hold window
  double max_compute_ms = 0;
  double time_to_dock = -1;  ///< first time within the tolerances
};

inline ControllerConfig loadConfig(const std::string& file, const std::vector<std::string>& overrides = {}) {
  params::Parameters p("berth_mppi");
  p.loadFile(file);
  for (const auto& o : overrides) p.setOverride(o);
  auto c = controllerConfigFromParameters(p);
  p.finalize();
  return c;
}

/// Runs `seconds` of closed loop from `start`; the final `hold_window` seconds are checked.
inline RunResult runClosedLoop(const ControllerConfig& cfg, VesselState s, const DockEstimate& dock,
                               double seconds, double hold_window = 10.0, double tol_pos = 0.05,
                               double tol_head_deg = 1.0, double tol_speed = 0.01,
                               std::vector<Pose2>* path = nullptr) {
  const VesselParams vp;
  ThrusterLayout layout = ThrusterLayout::paperDefault();
  for (auto& t : layout.thrusters) t.time_constant = 0.1;  // exercise the modelled lag
  Controller ctrl(cfg, vp, layout);
  const Footprint fp;
  Thrusts actual{}, command{};
  RunResult r;
  const int steps = int(std::lround(seconds / 0.01));
  for (int i = 0; i < steps; ++i) {
    if (i % 10 == 0) {
      const auto res = ctrl.compute(s, actual, dock, std::uint64_t(i / 10));
      command = res.thrusts;
      r.max_compute_ms = std::max(r.max_compute_ms, res.compute_ms);
      if (path) path->push_back({s.x, s.y, s.psi});
    }
    layout.updateActual(actual, command, 0.01);
    vesselStepRk4(vp, s, layout.toBodyForce(actual), 0.01);
    if (!dock.walls.empty() && hullTouchesWalls({s.x, s.y, s.psi}, fp, dock.walls)) r.contact = true;
    const double t = (i + 1) * 0.01;
    const double pe = std::hypot(s.x - dock.dock.x, s.y - dock.dock.y);
    const double he = std::abs(radToDeg(wrapAngle(s.psi - dock.dock.psi)));
    const double sp = std::hypot(s.u, s.v);
    if (r.time_to_dock < 0 && pe <= tol_pos && he <= tol_head_deg && sp <= tol_speed) r.time_to_dock = t;
    if (t > seconds - hold_window) {
      r.max_pos_err_hold = std::max(r.max_pos_err_hold, pe);
      r.max_head_err_hold_deg = std::max(r.max_head_err_hold_deg, he);
      r.max_speed_hold = std::max(r.max_speed_hold, sp);
    }
    r.pos_err = pe;
    r.head_err_deg = he;
    r.speed = sp;
    r.yaw_rate = s.r;
  }
  return r;
}

}  // namespace berth::mppi::loop
