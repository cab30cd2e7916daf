// Environmental disturbances: a body-frame generalised force tau_d added to the thrust.
//
// Contract: force(t, state) is called once per physics step with non-decreasing t and is held
// over that step. Stateful processes (gusts) advance by the time elapsed since the last call,
// using their own Rng seeded by reset(seed), so a seed replays the same disturbance exactly.
// Magnitudes are sized for the 12 kg vessel and its +/-6 N thrusters (12 N surge in total).
//
// Presets: none; current (world-frame water velocity, acting through the damping on the relative
// velocity: tau = d(nu) nu - d(nu_r) nu_r, nu_r = nu - R^T v_c, i.e. D R^T v_c for linear damping;
// the added-mass Coriolis of the current is neglected); wind (steady world-frame force plus
// first-order Gauss-Markov gusts per axis, with a yaw moment from a centre-of-pressure offset);
// waves (first-order wave force: a few sinusoids with seeded phases along one direction);
// current_wind (both, the campaign's preset).
#pragma once

#include "berth/core/rng.hpp"
#include "berth/core/vessel_model.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace berth::params {
class Parameters;
}

namespace berth::sim {

class Disturbance {
 public:
  virtual ~Disturbance() = default;
  /// Restarts the process at t = 0 with a fresh seed.
  virtual void reset(std::uint64_t seed) = 0;
  /// Body-frame force (N, N, N m) at time t for the vessel in `state`.
  virtual BodyForce force(double t, const VesselState& state) = 0;
};

struct CurrentSpec {
  double speed = 0.1;                ///< m/s
  double direction = 1.5707963267948966;  ///< world-frame direction the water flows towards (rad)
};

struct WindSpec {
  double mean_force = 1.0;          ///< N, steady part
  double direction = 3.141592653589793;   ///< world-frame direction the force pushes towards (rad)
  double gust_sigma = 0.5;          ///< N, stationary std of each world axis
  double gust_time_constant = 5.0;  ///< s
  double yaw_moment_arm = 0.1;      ///< m, centre of pressure ahead of base_link: N = arm * Y
};

struct WavesSpec {
  double amplitude = 0.5;       ///< N, amplitude of each component
  double period = 3.0;          ///< s, mean period (components spread over +/-20 %)
  double direction = 0.7853981633974483;  ///< world-frame direction of travel (rad)
  double yaw_amplitude = 0.05;  ///< N m per component
  int components = 3;
};

struct DisturbanceSpec {
  enum class Kind { none, current, wind, waves, current_wind };
  Kind kind = Kind::none;
  CurrentSpec current;
  WindSpec wind;
  WavesSpec waves;
};

const char* toString(DisturbanceSpec::Kind k);

class NoDisturbance final : public Disturbance {
 public:
  void reset(std::uint64_t) override {}
  BodyForce force(double, const VesselState&) override { return {0.0, 0.0, 0.0}; }
};

class CurrentDisturbance final : public Disturbance {
 public:
  CurrentDisturbance(const CurrentSpec& spec, const VesselParams& vessel) : spec_(spec), vessel_(vessel) {}
  void reset(std::uint64_t) override {}
  BodyForce force(double t, const VesselState& s) override;

 private:
  CurrentSpec spec_;
  VesselParams vessel_;
};

class WindDisturbance final : public Disturbance {
 public:
  explicit WindDisturbance(const WindSpec& spec) : spec_(spec) {}
  void reset(std::uint64_t seed) override;
  BodyForce force(double t, const VesselState& s) override;

 private:
  WindSpec spec_;
  Rng rng_;
  double gust_x_ = 0.0, gust_y_ = 0.0, last_t_ = 0.0;
};

class WaveDisturbance final : public Disturbance {
 public:
  explicit WaveDisturbance(const WavesSpec& spec) : spec_(spec) {}
  void reset(std::uint64_t seed) override;
  BodyForce force(double t, const VesselState& s) override;

 private:
  WavesSpec spec_;
  std::vector<double> omega_, phase_, yaw_phase_;
};

/// Sum of several disturbances (each reset with its own derived seed).
class CompositeDisturbance final : public Disturbance {
 public:
  void add(std::unique_ptr<Disturbance> d) { parts_.push_back(std::move(d)); }
  void reset(std::uint64_t seed) override;
  BodyForce force(double t, const VesselState& s) override;

 private:
  std::vector<std::unique_ptr<Disturbance>> parts_;
};

/// Builds the preset (not yet reset: call reset(seed) before use).
std::unique_ptr<Disturbance> makeDisturbance(const DisturbanceSpec& spec, const VesselParams& vessel);

/// Reads disturbance.preset (none|current|wind|waves|current_wind), disturbance.current.{speed,
/// direction}, disturbance.wind.{mean_force, direction, gust_sigma, gust_time_constant,
/// yaw_moment_arm}, disturbance.waves.{amplitude, period, direction, yaw_amplitude, components}.
/// Directions in rad, world frame. All keys are declared whatever the preset.
DisturbanceSpec disturbanceSpecFromParameters(params::Parameters& p);
/// The spec read from `p`, built and reset with `seed`.
std::unique_ptr<Disturbance> disturbanceFromParameters(params::Parameters& p, const VesselParams& vessel,
                                                       std::uint64_t seed);

}  // namespace berth::sim
