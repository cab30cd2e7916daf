#include "berth/core/thrusters.hpp"

#include <algorithm>
#include <cmath>

namespace berth {

ThrusterLayout ThrusterLayout::paperDefault() {
  ThrusterLayout l;
  // Row 3 of the paper's B is +a/2 for thruster 1, i.e. N = -y f with y = -a/2 (starboard).
  l.thrusters[0] = {"surge_starboard", 0.0, -0.225, 0.0, -6.0, 6.0, 0.0, 0.0};
  l.thrusters[1] = {"surge_port", 0.0, 0.225, 0.0, -6.0, 6.0, 0.0, 0.0};
  l.thrusters[2] = {"sway_bow", 0.45, 0.0, M_PI / 2, -6.0, 6.0, 0.0, 0.0};
  l.thrusters[3] = {"sway_stern", -0.45, 0.0, M_PI / 2, -6.0, 6.0, 0.0, 0.0};
  return l;
}

ThrusterLayout ThrusterLayout::vesselDefault() {
  ThrusterLayout l = paperDefault();
  for (auto& t : l.thrusters) {
    t.time_constant = 0.05;
    t.rate_limit = 0.0;
  }
  return l;
}

Eigen::Matrix<double, 3, kThrusterCount> ThrusterLayout::allocationMatrix() const {
  Eigen::Matrix<double, 3, kThrusterCount> b;
  for (int i = 0; i < kThrusterCount; ++i) {
    const auto& t = thrusters[i];
    const double c = std::cos(t.angle), s = std::sin(t.angle);
    b(0, i) = std::abs(c) < 1e-12 ? 0.0 : c;
    b(1, i) = std::abs(s) < 1e-12 ? 0.0 : s;
    b(2, i) = t.x * b(1, i) - t.y * b(0, i);
  }
  return b;
}

BodyForce ThrusterLayout::toBodyForce(const Thrusts& f) const {
  const auto b = allocationMatrix();
  const Eigen::Map<const Eigen::Matrix<double, kThrusterCount, 1>> fv(f.data());
  const Eigen::Vector3d tau = b * fv;
  return {tau.x(), tau.y(), tau.z()};
}

Thrusts ThrusterLayout::saturate(const Thrusts& f) const {
  Thrusts out{};
  for (int i = 0; i < kThrusterCount; ++i) {
    out[i] = std::isfinite(f[i]) ? std::clamp(f[i], thrusters[i].f_min, thrusters[i].f_max) : 0.0;
  }
  return out;
}

void ThrusterLayout::updateActual(Thrusts& actual, const Thrusts& command, double dt) const {
  const Thrusts cmd = saturate(command);
  for (int i = 0; i < kThrusterCount; ++i) {
    const auto& t = thrusters[i];
    double target = cmd[i];
    if (t.time_constant > 0.0) {
      target = actual[i] + (1.0 - std::exp(-dt / t.time_constant)) * (cmd[i] - actual[i]);
    }
    if (t.rate_limit > 0.0) {
      const double max_step = t.rate_limit * dt;
      target = std::clamp(target, actual[i] - max_step, actual[i] + max_step);
    }
    actual[i] = target;
  }
}

}  // namespace berth
