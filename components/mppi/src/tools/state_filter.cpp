#include "berth/mppi/tools/state_filter.hpp"

#include <cmath>

namespace berth::mppi {

VesselState StateFilter::update(const VesselState& m, double dt) {
  if (!s_.enabled || !(dt > 0.0)) return m;
  if (!started_) {
    started_ = true;
    est_ = m;
    outside_ = 0.0;
    return m;
  }
  // Predict with the mean of the last and the new body velocities, at the mid heading.
  const double r = 0.5 * (est_.r + m.r);
  const double psi_mid = est_.psi + 0.5 * r * dt;
  const double u = 0.5 * (est_.u + m.u), v = 0.5 * (est_.v + m.v);
  est_.x += (std::cos(psi_mid) * u - std::sin(psi_mid) * v) * dt;
  est_.y += (std::sin(psi_mid) * u + std::cos(psi_mid) * v) * dt;
  est_.psi = wrapAngle(est_.psi + r * dt);
  est_.u = m.u;
  est_.v = m.v;
  est_.r = m.r;
  const double ex = m.x - est_.x, ey = m.y - est_.y, epsi = wrapAngle(m.psi - est_.psi);
  if (std::hypot(ex, ey) > s_.gate || std::abs(epsi) > s_.heading_gate) {
    outside_ += dt;
    if (outside_ > s_.gate_timeout) {
      est_ = m;
      outside_ = 0.0;
    }
    return est_;
  }
  outside_ = 0.0;
  const double kp = 1.0 - std::exp(-dt / s_.position_time_constant);
  const double kh = 1.0 - std::exp(-dt / s_.heading_time_constant);
  est_.x += kp * ex;
  est_.y += kp * ey;
  est_.psi = wrapAngle(est_.psi + kh * epsi);
  return est_;
}

DockEstimate DockFilter::update(const DockEstimate& est, double dt) {
  if (!(s_.dock_time_constant > 0.0) || !est.valid) return est;
  const double jump = std::hypot(est.dock.x - dock_.x, est.dock.y - dock_.y);
  if (!started_ || jump > s_.dock_gate || std::abs(wrapAngle(est.dock.psi - dock_.psi)) > 0.2) {
    started_ = true;
    dock_ = est.dock;
    entry_ = est.entry;
    return est;
  }
  const double k = 1.0 - std::exp(-std::max(dt, 0.0) / s_.dock_time_constant);
  dock_.x += k * (est.dock.x - dock_.x);
  dock_.y += k * (est.dock.y - dock_.y);
  dock_.psi = wrapAngle(dock_.psi + k * wrapAngle(est.dock.psi - dock_.psi));
  entry_ += k * (est.entry - entry_);
  // The walls move with the averaged dock: the estimate's walls shifted by (averaged - new) dock.
  DockEstimate out = est;
  const Vec2 off = Vec2{dock_.x, dock_.y} - Vec2{est.dock.x, est.dock.y};
  out.dock = dock_;
  out.entry = entry_;
  for (auto& w : out.walls) w = {w.a + off, w.b + off};
  return out;
}

}  // namespace berth::mppi
