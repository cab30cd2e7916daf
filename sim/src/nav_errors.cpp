// NavErrorModel (nav_errors.hpp): bias, jumps, output rate and delay of the published odometry.
#include "berth/sim/nav_errors.hpp"

#include "berth/core/geometry.hpp"

#include <cmath>
#include <numbers>

namespace berth::sim {

NavErrorModel::NavErrorModel(const NavErrorSpec& spec) : spec_(spec) { reset(1); }

void NavErrorModel::reset(std::uint64_t seed) {
  bias_rng_.reseed(seed, rng_stream::kNavBias);
  jump_rng_.reseed(seed, rng_stream::kNavJumps);
  // Gauss-Markov: the bias is already there when the episode starts (its stationary law);
  // a random walk starts at zero.
  const bool gm = spec_.bias_time_constant > 0.0;
  bx_ = gm ? spec_.bias_position_sigma * bias_rng_.normal() : 0.0;
  by_ = gm ? spec_.bias_position_sigma * bias_rng_.normal() : 0.0;
  bpsi_ = gm ? spec_.bias_heading_sigma * bias_rng_.normal() : 0.0;
  jx_ = jy_ = jump_end_ = 0.0;
  jump_on_ = false;
  jumps_ = 0;
  last_t_ = next_sample_t_ = 0.0;
  started_ = false;
  queue_.clear();
}

void NavErrorModel::advanceBias(double dt) {
  if (dt <= 0.0) return;
  const double tau = spec_.bias_time_constant;
  const double phi = tau > 0.0 ? std::exp(-dt / tau) : 1.0;
  // Gauss-Markov: exact discretisation; random walk: sigma^2 dt per step.
  const double q = tau > 0.0 ? std::sqrt(std::max(0.0, 1.0 - phi * phi)) : std::sqrt(dt);
  if (spec_.bias_position_sigma > 0.0) {
    bx_ = phi * bx_ + spec_.bias_position_sigma * q * bias_rng_.normal();
    by_ = phi * by_ + spec_.bias_position_sigma * q * bias_rng_.normal();
  }
  if (spec_.bias_heading_sigma > 0.0) bpsi_ = phi * bpsi_ + spec_.bias_heading_sigma * q * bias_rng_.normal();
}

void NavErrorModel::advanceJumps(double t, double dt) {
  if (!(spec_.jump_rate > 0.0 && spec_.jump_magnitude > 0.0)) return;
  if (jump_on_ && t >= jump_end_ - 1e-9) jump_on_ = false;
  if (dt <= 0.0 || jump_on_) return;
  if (jump_rng_.uniform() < 1.0 - std::exp(-spec_.jump_rate * dt)) {
    const double a = jump_rng_.uniform(0.0, 2.0 * std::numbers::pi);
    jx_ = spec_.jump_magnitude * std::cos(a);
    jy_ = spec_.jump_magnitude * std::sin(a);
    jump_end_ = t + spec_.jump_duration;
    jump_on_ = true;
    ++jumps_;
  }
}

bool NavErrorModel::tick(double t, const VesselState& measured) {
  const double dt = started_ ? t - last_t_ : 0.0;
  started_ = true;
  last_t_ = t;
  advanceBias(dt);
  advanceJumps(t, dt);
  if (spec_.rate_hz > 0.0) {
    if (t < next_sample_t_ - 1e-9) return false;
    // The next sample on the rate's grid (no drift of the grid with the tick times).
    const double period = 1.0 / spec_.rate_hz;
    next_sample_t_ = (std::floor(t / period + 1e-6) + 1.0) * period;
  }
  NavSample s{t, measured};
  s.state.x += bx_ + jumpX();
  s.state.y += by_ + jumpY();
  s.state.psi = wrapAngle(s.state.psi + bpsi_);
  queue_.push_back(s);
  return true;
}

bool NavErrorModel::pop(double t, NavSample& out) {
  if (queue_.empty() || queue_.front().stamp + spec_.delay > t + 1e-9) return false;
  out = queue_.front();
  queue_.pop_front();
  return true;
}

}  // namespace berth::sim
