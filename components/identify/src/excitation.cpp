#include "berth/identify/excitation.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace berth::identify {
namespace {

// The levels a hold draws from (fractions of the amplitude); zero is drawn one time in seven.
constexpr double kLevels[] = {-1.0, -0.6, -0.3, 0.0, 0.3, 0.6, 1.0};

}  // namespace

Excitation::Excitation(const ExcitationConfig& cfg, const ThrusterLayout& layout)
    : cfg_(cfg), layout_(layout), rng_(cfg.seed, 0x1D) {
  const Eigen::Matrix<double, 3, kThrusterCount> B = layout_.allocationMatrix();
  if (std::abs((B * B.transpose()).determinant()) < 1e-9) {
    throw std::invalid_argument(
        "thrusters.t<i>.{x, y, angle}: the four thrusters cannot make surge, sway and yaw independently (the "
        "allocation matrix has rank < 3): the vessel cannot be excited on every axis");
  }
  for (int axis = 0; axis < 3; ++axis) {
    BodyForce unit{axis == 0 ? 1.0 : 0.0, axis == 1 ? 1.0 : 0.0, axis == 2 ? 1.0 : 0.0};
    // The largest multiple of the unit force the (unsaturated) allocation keeps within limits.
    const Thrusts f = allocate(unit);
    double s = 1e9;
    for (int j = 0; j < kThrusterCount; ++j) {
      const auto& t = layout_.thrusters[static_cast<std::size_t>(j)];
      const double fj = f[static_cast<std::size_t>(j)];
      if (fj > 1e-12) s = std::min(s, t.f_max / fj);
      if (fj < -1e-12) s = std::min(s, t.f_min / fj);
    }
    limit_[static_cast<std::size_t>(axis)] = s < 1e9 ? s : 0.0;
  }
}

Thrusts Excitation::allocate(const BodyForce& f) const {
  const Eigen::Matrix<double, 3, kThrusterCount> B = layout_.allocationMatrix();
  // The least-norm allocation B^T (B B^T)^-1 tau (B has full row rank for any usable layout).
  const Eigen::Matrix3d BBt = B * B.transpose();
  const Eigen::Vector4d x = B.transpose() * BBt.inverse() * Eigen::Vector3d(f.X, f.Y, f.N);
  return {x(0), x(1), x(2), x(3)};
}

Thrusts Excitation::command(double t, const VesselState& s) {
  if (!started_) {
    centre_ = Vec2(s.x, s.y);
    started_ = true;
    until_ = {t, t, t};
  }
  for (std::size_t axis = 0; axis < 3; ++axis) {
    if (t + 1e-9 >= until_[axis]) {
      const auto k = static_cast<std::size_t>(rng_.uniform() * 7.0);
      level_[axis] = cfg_.axes[axis] ? kLevels[std::min<std::size_t>(k, 6)] * cfg_.amplitude * limit_[axis] : 0.0;
      until_[axis] = t + rng_.uniform(cfg_.min_hold_s, cfg_.max_hold_s);
    }
  }
  BodyForce f{level_[0], level_[1], level_[2]};
  const double c = std::cos(s.psi), sn = std::sin(s.psi);
  // The safe area: beyond the radius, surge and sway push back towards the centre (world
  // frame), damped by the velocity towards the outside.
  const Vec2 off = Vec2(s.x, s.y) - centre_;
  const double d = off.norm();
  if (d > cfg_.radius) {
    const Vec2 in = -off / d;
    const Vec2 vel(s.u * c - s.v * sn, s.u * sn + s.v * c);
    const double push = std::min(1.0, cfg_.return_gain * (d - cfg_.radius) + std::max(0.0, -vel.dot(in)));
    const double fx = in.x() * push, fy = in.y() * push;  // world, as fractions of the axis limits
    f.X = (fx * c + fy * sn) * limit_[0];
    f.Y = (-fx * sn + fy * c) * limit_[1];
  }
  // Speed limits: the force along a too-fast motion is cut.
  const double speed = std::hypot(s.u, s.v);
  if (speed > cfg_.max_speed) {
    const double along = (f.X * s.u + f.Y * s.v) / speed;
    if (along > 0.0) {
      f.X -= along * s.u / speed;
      f.Y -= along * s.v / speed;
    }
  }
  if (std::abs(s.r) > cfg_.max_yaw_rate && f.N * s.r > 0.0) f.N = 0.0;
  demand_ = f;
  // Allocation, then a common scale so every thruster is within its limits (the direction of the
  // demanded force is kept).
  Thrusts th = allocate(f);
  double scale = 1.0;
  for (int j = 0; j < kThrusterCount; ++j) {
    const auto& spec = layout_.thrusters[static_cast<std::size_t>(j)];
    const double fj = th[static_cast<std::size_t>(j)];
    if (fj > spec.f_max && fj > 0.0) scale = std::min(scale, spec.f_max / fj);
    if (fj < spec.f_min && fj < 0.0) scale = std::min(scale, spec.f_min / fj);
  }
  for (auto& x : th) x *= scale;
  return layout_.saturate(th);
}

}  // namespace berth::identify
