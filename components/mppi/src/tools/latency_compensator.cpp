#include "berth/mppi/tools/latency_compensator.hpp"

#include <algorithm>
#include <cmath>

namespace berth::mppi {

LatencyCompensator::LatencyCompensator(LatencySettings s, const VesselParams& vessel, const ThrusterLayout& layout,
                                       double dt)
    : s_(s), vessel_(vessel), layout_(layout), dt_(dt) {}

void LatencyCompensator::reset(const Thrusts& actual) {
  sent_.clear();
  initial_ = actual;
  actual_ = actual;
  started_ = false;
}

Thrusts LatencyCompensator::commandAt(double tau) const {
  Thrusts c = initial_;
  for (const Sent& s : sent_) {
    if (s.start <= tau + 1e-9) c = s.command;
  }
  return c;
}

const Thrusts& LatencyCompensator::advanceTo(double t, const ThrusterHealth& health) {
  if (!started_) {
    started_ = true;
    t_ = t;
    actual_ = health.apply(actual_);
    return actual_;
  }
  const double h = dt_ / std::max(1, s_.substeps);
  // Substeps of h from t_ to t (the last one shorter); each takes the command acting at its middle.
  for (double tau = t_; tau < t - 1e-9; tau += h) {
    const double step = std::min(h, t - tau);
    layout_.updateActual(actual_, commandAt(tau + 0.5 * step), step);
  }
  actual_ = health.apply(actual_);
  t_ = std::max(t_, t);
  return actual_;
}

PredictedState LatencyCompensator::predict(const VesselState& measured, const ThrusterHealth& health,
                                           double fx_world, double fy_world, double n) const {
  PredictedState p{measured, actual_};
  const double h = dt_ / std::max(1, s_.substeps), end = t_ + s_.total();
  for (double tau = t_; tau < end - 1e-9; tau += h) {
    const double step = std::min(h, end - tau);
    layout_.updateActual(p.actual, commandAt(tau + 0.5 * step), step);
    p.actual = health.apply(p.actual);
    const BodyForce thrust = layout_.toBodyForce(p.actual);
    const double c = std::cos(p.state.psi), sn = std::sin(p.state.psi);
    vesselStepRk4(vessel_, p.state,
                  BodyForce{thrust.X + c * fx_world + sn * fy_world, thrust.Y + c * fy_world - sn * fx_world,
                            thrust.N + n},
                  step);
  }
  return p;
}

void LatencyCompensator::record(double t, const Thrusts& command) {
  sent_.push_back({t + s_.total(), command});
  // Keep what can still act after the oldest time asked for (t_), plus the one acting then.
  while (sent_.size() > 1 && sent_[1].start <= t_ + 1e-9) {
    initial_ = sent_.front().command;
    sent_.pop_front();
  }
}

}  // namespace berth::mppi
