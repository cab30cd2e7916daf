// Navigation errors of the published odometry, like a GNSS/INS (realism.hpp, docs/realism.md):
// a drifting bias on x, y (world frame) and heading, rare multipath position jumps, a lower
// output rate and a delivery delay. The truth stays with the simulator: this only shapes what
// /odom says.
//
// Contract: tick(t, measured) is called at every odometry tick with non-decreasing t and the
// state as measured (truth plus white noise). A measurement is taken when the output rate is due
// (every tick for rate 0), the bias and any jump are added, and it is queued; pop(t, out) then
// hands out, oldest first, every queued measurement whose stamp + delay <= t. Bias: first-order
// Gauss-Markov b' = -b / tau + w, discretised exactly (b_k+1 = phi b_k + sigma sqrt(1 - phi^2)
// n, phi = exp(-dt / tau)), starting from its stationary distribution; tau = 0 is a random walk
// from 0 with sigma per sqrt(s). Jumps start as a Poisson process (rate per second), each an
// offset of jump_magnitude in a uniformly drawn direction for jump_duration. Bias and jumps draw
// from their own streams of the seed (rng_stream::kNavBias, kNavJumps).
#pragma once

#include "berth/core/rng.hpp"
#include "berth/core/vessel_model.hpp"
#include "berth/sim/realism.hpp"

#include <cstdint>
#include <deque>

namespace berth::sim {

struct NavSample {
  double stamp = 0.0;  ///< s, when the measurement was taken
  VesselState state{};
};

class NavErrorModel {
 public:
  explicit NavErrorModel(const NavErrorSpec& spec = {});

  void reset(std::uint64_t seed);
  const NavErrorSpec& spec() const { return spec_; }
  /// One odometry tick at time t with the measured state; false when the output rate skipped it.
  bool tick(double t, const VesselState& measured);
  /// The oldest measurement due for delivery at time t, if any.
  bool pop(double t, NavSample& out);

  /// Current bias (x m, y m, heading rad) and jump offset (x, y m), for tests and logs.
  double biasX() const { return bx_; }
  double biasY() const { return by_; }
  double biasHeading() const { return bpsi_; }
  double jumpX() const { return jump_on_ ? jx_ : 0.0; }
  double jumpY() const { return jump_on_ ? jy_ : 0.0; }
  std::int64_t jumpsStarted() const { return jumps_; }

 private:
  void advanceBias(double dt);
  void advanceJumps(double t, double dt);

  NavErrorSpec spec_;
  Rng bias_rng_, jump_rng_;
  double bx_ = 0.0, by_ = 0.0, bpsi_ = 0.0;
  double jx_ = 0.0, jy_ = 0.0, jump_end_ = 0.0;
  bool jump_on_ = false;
  std::int64_t jumps_ = 0;
  double last_t_ = 0.0, next_sample_t_ = 0.0;
  bool started_ = false;
  std::deque<NavSample> queue_;
};

}  // namespace berth::sim
