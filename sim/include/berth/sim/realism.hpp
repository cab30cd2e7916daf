// Simulator realism: the ways the simulated world departs from what Berth's controller and
// perception assume, all off by default (preset `none` leaves the simulator bit-identical to a
// simulator without this file), each seeded from the episode seed on its own named stream
// (berth/core/rng.hpp), so turning one part on never changes the draws of another.
//
// Parts (each is documented, with its keys, ranges and the presets' values, in docs/realism.md):
//  - plant-model mismatch: the simulated vessel's mass, inertia, linear and quadratic damping
//    scaled by factors drawn per episode, uniform in [1 - f, 1 + f], against the nominal vessel.*
//    values (which the controller's model.vessel.* equal by default);
//  - actuators: per-thruster gain error (drawn per episode), a dead-band, a slower lag than
//    modelled, a command latency, and a thruster that fails mid-run (stuck at zero or stuck at
//    the thrust it was delivering);
//  - navigation (the published /odom, like a GNSS/INS; truth stays the truth for the episode):
//    a drifting bias (first-order Gauss-Markov, or a random walk for time constant 0) on x, y and
//    heading, rare position jumps (multipath), a lower output rate and a delivery delay (white
//    noise: odometry.position_sigma / heading_sigma, whose defaults the preset sets);
//  - LiDAR: sensor models (lidar.model, defaults set by the preset), dropouts, spurious near
//    returns (spray, rain), a mount error perception is not told, the scan's latency (header
//    stamp earlier than publication) and motion distortion (each ray at its own time's pose).
//
// Presets (realism.preset): none | moderate | harsh; every key can be overridden one by one.
#pragma once

#include "berth/core/geometry.hpp"

#include <array>
#include <string>
#include <vector>

namespace berth::params {
class Parameters;
}

namespace berth::sim {

struct MismatchSpec {
  double mass = 0.0;               ///< m11, m22 factors uniform in [1 - mass, 1 + mass]
  double inertia = 0.0;            ///< m33
  double linear_damping = 0.0;     ///< d11, d22, d33
  double quadratic_damping = 0.0;  ///< d11q, d22q, d33q
  bool active() const { return mass > 0.0 || inertia > 0.0 || linear_damping > 0.0 || quadratic_damping > 0.0; }
};

enum class FailureMode { none, zero, stuck, random };
const char* toString(FailureMode m);

struct ThrusterFailureSpec {
  FailureMode mode = FailureMode::none;
  double probability = 0.0;  ///< chance per episode that one thruster fails
  int thruster = -1;         ///< which one (0..3); -1: drawn
  double time = -1.0;        ///< s; negative: drawn uniformly in [window_start, window_end]
  double window_start = 10.0, window_end = 30.0;  ///< s
  bool active() const { return mode != FailureMode::none && probability > 0.0; }
};

struct ActuatorSpec {
  double gain_error = 0.0;  ///< per-thruster gain drawn uniform in [1 - g, 1 + g]
  double deadband = 0.0;    ///< N: |command| below it gives no thrust
  double lag_factor = 1.0;  ///< plant time constant = modelled time constant x this
  double latency = 0.0;     ///< s between a command's arrival and the drive acting on it
  ThrusterFailureSpec failure;
  bool active() const {
    return gain_error > 0.0 || deadband > 0.0 || lag_factor != 1.0 || latency > 0.0 || failure.active();
  }
};

struct NavErrorSpec {
  double bias_position_sigma = 0.0;  ///< m: stationary std (Gauss-Markov) or m/sqrt(s) (random walk)
  double bias_heading_sigma = 0.0;   ///< rad: likewise
  double bias_time_constant = 60.0;  ///< s; 0: random walk
  double jump_rate = 0.0;            ///< multipath jumps per second (Poisson)
  double jump_magnitude = 0.0;       ///< m, length of the jump's offset (random direction)
  double jump_duration = 2.0;        ///< s a jump lasts
  double rate_hz = 0.0;              ///< output rate; 0: every odometry tick (odom.rate_hz)
  double delay = 0.0;                ///< s between a measurement and its delivery
  bool active() const {
    return bias_position_sigma > 0.0 || bias_heading_sigma > 0.0 || (jump_rate > 0.0 && jump_magnitude > 0.0) ||
           rate_hz > 0.0 || delay > 0.0;
  }
};

struct LidarErrorSpec {
  double dropout_probability = 0.0;  ///< chance a return is lost (own stream; +inf)
  double spray_probability = 0.0;    ///< chance a ray sees a spurious near return
  double spray_max_range = 2.0;      ///< m, spray returns uniform in [range_min, this]
  Pose2 mount_error{};               ///< true mount = lidar.mount composed with this; not published
  double latency = 0.0;              ///< s from the first ray (header stamp) to publication
  bool motion_distortion = false;    ///< each ray at the pose of its own time in the sweep
  bool active() const {
    return dropout_probability > 0.0 || spray_probability > 0.0 || mount_error.x != 0.0 || mount_error.y != 0.0 ||
           mount_error.psi != 0.0 || latency > 0.0 || motion_distortion;
  }
};

struct RealismConfig {
  std::string preset = "none";
  MismatchSpec mismatch;
  ActuatorSpec actuators;
  NavErrorSpec nav;
  LidarErrorSpec lidar;
  // Defaults the preset gives to keys outside realism.* (overridable like any key).
  double odom_position_sigma = 0.0, odom_heading_sigma = 0.0;  ///< odometry.*_sigma
  std::string lidar_model = "paper";                           ///< lidar.model
  bool active() const { return mismatch.active() || actuators.active() || nav.active() || lidar.active(); }
};

/// The names realism.preset accepts, and the preset's values. Throws std::invalid_argument on an
/// unknown name.
const std::vector<std::string>& realismPresetNames();
RealismConfig realismPreset(const std::string& name);

/// Declares realism.preset and every realism.* key with the preset's value as its default (so
/// the file or the command line overrides key by key) and reads them. Throws
/// params::ParameterError naming the key on a bad value or a contradictory pair.
RealismConfig realismConfigFromParameters(params::Parameters& p);

}  // namespace berth::sim
