// Plant mismatch draw and the ActuatorModel (actuators.hpp).
#include "berth/sim/actuators.hpp"

#include <algorithm>
#include <cmath>

namespace berth::sim {

namespace actuator_detail {
double factor(Rng& rng, double bound) { return 1.0 + bound * (2.0 * rng.uniform() - 1.0); }
}  // namespace actuator_detail

VesselParams drawPlant(const VesselParams& nominal, const MismatchSpec& spec, Rng& rng) {
  using actuator_detail::factor;
  VesselParams p = nominal;
  p.m11 *= factor(rng, spec.mass);
  p.m22 *= factor(rng, spec.mass);
  p.m33 *= factor(rng, spec.inertia);
  p.d11 *= factor(rng, spec.linear_damping);
  p.d22 *= factor(rng, spec.linear_damping);
  p.d33 *= factor(rng, spec.linear_damping);
  p.d11q *= factor(rng, spec.quadratic_damping);
  p.d22q *= factor(rng, spec.quadratic_damping);
  p.d33q *= factor(rng, spec.quadratic_damping);
  rng.uniform();  // the tenth draw, reserved (keeps the gains' draws fixed if a factor is added)
  return p;
}

ActuatorModel::ActuatorModel(const ThrusterLayout& nominal, const ActuatorSpec& spec, double physics_dt)
    : plant_(nominal), spec_(spec), dt_(physics_dt) {
  for (auto& t : plant_.thrusters) t.time_constant *= spec_.lag_factor;
  const auto steps = static_cast<std::size_t>(std::llround(spec_.latency / dt_));
  delay_line_.assign(steps + 1, Thrusts{});
}

void ActuatorModel::reset(std::uint64_t seed, Rng& mismatch_rng) {
  for (auto& g : gain_) g = actuator_detail::factor(mismatch_rng, spec_.gain_error);
  std::fill(delay_line_.begin(), delay_line_.end(), Thrusts{});
  delay_next_ = 0;
  drive_ = stuck_ = Thrusts{};
  fault_.fill(ThrusterFault::none);
  fault_time_.fill(-1.0);
  Rng rng(seed, rng_stream::kThrusterFault);
  const ThrusterFailureSpec& f = spec_.failure;
  const double u_fails = rng.uniform(), u_which = rng.uniform(), u_time = rng.uniform(), u_kind = rng.uniform();
  rng.uniform();  // reserved
  planned_ = {};
  if (!f.active() || u_fails >= f.probability) return;
  planned_.fails = true;
  planned_.thruster = f.thruster >= 0 ? f.thruster : std::min(kThrusterCount - 1, static_cast<int>(u_which * kThrusterCount));
  planned_.time = f.time >= 0.0 ? f.time : f.window_start + u_time * (f.window_end - f.window_start);
  const FailureMode mode = f.mode == FailureMode::random ? (u_kind < 0.5 ? FailureMode::zero : FailureMode::stuck) : f.mode;
  planned_.kind = mode == FailureMode::zero ? ThrusterFault::stuck_zero : ThrusterFault::stuck_value;
}

void ActuatorModel::step(double t, const Thrusts& command, Thrusts& actual) {
  // Delay line: the command written now comes out latency / dt steps later.
  delay_line_[delay_next_] = command;
  delay_next_ = (delay_next_ + 1) % delay_line_.size();
  const Thrusts& delayed = delay_line_[delay_next_];
  for (std::size_t i = 0; i < drive_.size(); ++i) {
    double f = std::abs(delayed[i]) < spec_.deadband ? 0.0 : delayed[i] * gain_[i];
    f = std::clamp(f, plant_.thrusters[i].f_min, plant_.thrusters[i].f_max);
    drive_[i] = f;
  }
  if (planned_.fails && fault_[static_cast<std::size_t>(planned_.thruster)] == ThrusterFault::none &&
      t >= planned_.time - 1e-9) {
    const auto i = static_cast<std::size_t>(planned_.thruster);
    fault_[i] = planned_.kind;
    fault_time_[i] = t;
    stuck_[i] = planned_.kind == ThrusterFault::stuck_value ? actual[i] : 0.0;
  }
  plant_.updateActual(actual, drive_, dt_);
  for (std::size_t i = 0; i < actual.size(); ++i) {
    if (fault_[i] != ThrusterFault::none) actual[i] = stuck_[i];
  }
}

}  // namespace berth::sim
