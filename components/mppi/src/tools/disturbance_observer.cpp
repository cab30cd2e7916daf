#include "berth/mppi/tools/disturbance_observer.hpp"

#include <algorithm>
#include <cmath>

namespace berth::mppi {

DisturbanceObserver::DisturbanceObserver(DisturbanceObserverSettings s, const VesselParams& vessel,
                                         const ThrusterLayout& layout)
    : s_(s), vessel_(vessel), layout_(layout) {}

void DisturbanceObserver::reset() {
  have_prev_ = false;
  have_sample_ = false;
  fx_ = fy_ = n_ = 0.0;
  sample_ = {0.0, 0.0, 0.0};
}

void DisturbanceObserver::update(const VesselState& now, const Thrusts& thrust_before,
                                 const Thrusts& thrust_now, double dt) {
  if (!s_.enabled || !(dt > 0.0)) return;
  if (!have_prev_) {
    prev_ = now;
    have_prev_ = true;
    return;
  }
  Thrusts mean{};
  for (int i = 0; i < kThrusterCount; ++i) mean[i] = 0.5 * (thrust_before[i] + thrust_now[i]);
  const BodyForce thrust = layout_.toBodyForce(mean);
  // Predict with the model plus the current estimate (rotated into the body frame each substep).
  VesselState s = prev_;
  const int n_steps = std::max(1, static_cast<int>(s_.substeps));
  const double h = dt / n_steps;
  for (int i = 0; i < n_steps; ++i) {
    const double c = std::cos(s.psi), sn = std::sin(s.psi);
    const BodyForce f{thrust.X + c * fx_ + sn * fy_, thrust.Y + c * fy_ - sn * fx_, thrust.N + n_};
    vesselStepRk4(vessel_, s, f, h);
  }
  const double rx = vessel_.m11 * (now.u - s.u) / dt;
  const double ry = vessel_.m22 * (now.v - s.v) / dt;
  const double rn = vessel_.m33 * (now.r - s.r) / dt;
  const double c = std::cos(now.psi), sn = std::sin(now.psi);
  // The force over this period alone: the estimate the prediction used plus what it missed.
  sample_ = {fx_ + (c * rx - sn * ry), fy_ + (sn * rx + c * ry), n_ + rn};
  have_sample_ = std::isfinite(sample_[0]) && std::isfinite(sample_[1]) && std::isfinite(sample_[2]);
  const double k = std::min(1.0, dt / s_.time_constant);
  fx_ += k * (c * rx - sn * ry);
  fy_ += k * (sn * rx + c * ry);
  n_ += k * rn;
  const double mag = std::hypot(fx_, fy_);
  if (mag > s_.max_force) {
    fx_ *= s_.max_force / mag;
    fy_ *= s_.max_force / mag;
  }
  n_ = std::clamp(n_, -s_.max_moment, s_.max_moment);
  if (!std::isfinite(fx_) || !std::isfinite(fy_) || !std::isfinite(n_)) reset();
  prev_ = now;
}

}  // namespace berth::mppi
