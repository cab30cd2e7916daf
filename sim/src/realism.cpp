// Realism presets and the realism.* parameters (realism.hpp). Values and the reasons for them:
// docs/realism.md.
#include "berth/sim/realism.hpp"

#include "berth/core/geometry.hpp"
#include "berth/core/parameters.hpp"

#include <stdexcept>

namespace berth::sim {

const char* toString(FailureMode m) {
  switch (m) {
    case FailureMode::none: return "none";
    case FailureMode::zero: return "zero";
    case FailureMode::stuck: return "stuck";
    case FailureMode::random: return "random";
  }
  return "?";
}

namespace realism_presets {

RealismConfig moderate() {
  RealismConfig c;
  c.preset = "moderate";
  c.mismatch = {0.20, 0.20, 0.20, 0.20};
  c.actuators.gain_error = 0.05;
  c.actuators.deadband = 0.1;
  c.actuators.lag_factor = 2.0;
  c.actuators.latency = 0.1;
  c.nav.bias_position_sigma = 0.02;
  c.nav.bias_heading_sigma = degToRad(0.2);
  c.nav.bias_time_constant = 60.0;
  c.nav.jump_rate = 0.005;
  c.nav.jump_magnitude = 0.2;
  c.nav.jump_duration = 2.0;
  c.nav.rate_hz = 10.0;
  c.nav.delay = 0.1;
  c.lidar.dropout_probability = 0.02;
  c.lidar.mount_error = {0.0, 0.0, degToRad(0.5)};
  c.lidar.latency = 0.1;
  c.lidar.motion_distortion = true;
  c.odom_position_sigma = 0.02;
  c.odom_heading_sigma = degToRad(0.3);
  c.lidar_model = "hokuyo_ust20";
  return c;
}

RealismConfig harsh() {
  RealismConfig c;
  c.preset = "harsh";
  c.mismatch = {0.35, 0.35, 0.35, 0.35};
  c.actuators.gain_error = 0.10;
  c.actuators.deadband = 0.3;
  c.actuators.lag_factor = 3.0;
  c.actuators.latency = 0.2;
  c.actuators.failure = {FailureMode::random, 0.2, -1, -1.0, 10.0, 30.0};
  c.nav.bias_position_sigma = 0.05;
  c.nav.bias_heading_sigma = degToRad(0.5);
  c.nav.bias_time_constant = 30.0;
  c.nav.jump_rate = 0.01;
  c.nav.jump_magnitude = 0.5;
  c.nav.jump_duration = 2.0;
  c.nav.rate_hz = 10.0;
  c.nav.delay = 0.2;
  c.lidar.dropout_probability = 0.05;
  c.lidar.spray_probability = 0.01;
  c.lidar.spray_max_range = 2.0;
  c.lidar.mount_error = {0.02, 0.01, degToRad(1.0)};
  c.lidar.latency = 0.2;
  c.lidar.motion_distortion = true;
  c.odom_position_sigma = 0.05;
  c.odom_heading_sigma = degToRad(1.0);
  c.lidar_model = "rplidar_a2";
  return c;
}

FailureMode failureModeFrom(const std::string& s) {
  if (s == "zero") return FailureMode::zero;
  if (s == "stuck") return FailureMode::stuck;
  if (s == "random") return FailureMode::random;
  return FailureMode::none;
}

void readMismatch(params::Parameters& p, MismatchSpec& m) {
  const std::string r = " (fraction: the plant's factor is drawn per episode uniform in [1 - f, 1 + f])";
  m.mass = p.declareDouble("realism.mismatch.mass", m.mass, 0.0, 0.9, "m11, m22 of the plant vs vessel.*" + r);
  m.inertia = p.declareDouble("realism.mismatch.inertia", m.inertia, 0.0, 0.9, "m33 of the plant" + r);
  m.linear_damping =
      p.declareDouble("realism.mismatch.linear_damping", m.linear_damping, 0.0, 0.9, "d11, d22, d33 of the plant" + r);
  m.quadratic_damping = p.declareDouble("realism.mismatch.quadratic_damping", m.quadratic_damping, 0.0, 0.9,
                                        "d11q, d22q, d33q of the plant" + r);
}

void readFailure(params::Parameters& p, ThrusterFailureSpec& f) {
  f.mode = failureModeFrom(p.declareString("realism.thrusters.failure.mode", toString(f.mode),
                                           {"none", "zero", "stuck", "random"},
                                           "a thruster failing mid-run: none, zero (no thrust), stuck (jammed at "
                                           "the thrust it was delivering) or random (zero or stuck, drawn)"));
  f.probability = p.declareDouble("realism.thrusters.failure.probability", f.probability, 0.0, 1.0,
                                  "chance per episode that one thruster fails (drawn from the seed)");
  f.thruster = static_cast<int>(p.declareInt("realism.thrusters.failure.thruster", f.thruster, -1, 3,
                                             "the failing thruster 0..3; -1: drawn"));
  f.time = p.declareDouble("realism.thrusters.failure.time", f.time, -1.0, 1e6,
                           "sim time of the failure (s); -1: drawn uniformly in failure.window");
  const auto w = p.declareDoubleList("realism.thrusters.failure.window", {f.window_start, f.window_end}, 2, 0.0, 1e6,
                                     "[start, end] s of the drawn failure time");
  f.window_start = w[0];
  f.window_end = w[1];
  if (f.window_end < f.window_start) {
    throw params::ParameterError("parameter 'realism.thrusters.failure.window': expected [start, end] with start <= end");
  }
}

void readActuators(params::Parameters& p, ActuatorSpec& a) {
  a.gain_error = p.declareDouble("realism.thrusters.gain_error", a.gain_error, 0.0, 0.9,
                                 "per-thruster gain drawn per episode uniform in [1 - g, 1 + g]");
  a.deadband = p.declareDouble("realism.thrusters.deadband", a.deadband, 0.0, 6.0,
                               "N: a command smaller than this gives no thrust");
  a.lag_factor = p.declareDouble("realism.thrusters.lag_factor", a.lag_factor, 1.0, 20.0,
                                 "the plant's thruster time constant = thrusters.t<i>.time_constant x this");
  a.latency = p.declareDouble("realism.thrusters.latency", a.latency, 0.0, 2.0,
                              "s between a command's arrival and the drives acting on it");
  readFailure(p, a.failure);
}

void readNav(params::Parameters& p, NavErrorSpec& n) {
  n.bias_position_sigma = p.declareDouble("realism.nav.bias_position_sigma", n.bias_position_sigma, 0.0, 10.0,
                                          "/odom x, y bias: stationary std (m), or m/sqrt(s) for a random walk");
  n.bias_heading_sigma = p.declareDouble("realism.nav.bias_heading_sigma", n.bias_heading_sigma, 0.0, 1.0,
                                         "/odom heading bias: stationary std (rad), or rad/sqrt(s)");
  n.bias_time_constant = p.declareDouble("realism.nav.bias_time_constant", n.bias_time_constant, 0.0, 1e5,
                                         "bias correlation time (s, first-order Gauss-Markov); 0: random walk");
  n.jump_rate = p.declareDouble("realism.nav.jump_rate", n.jump_rate, 0.0, 10.0,
                                "multipath position jumps per second (Poisson)");
  n.jump_magnitude =
      p.declareDouble("realism.nav.jump_magnitude", n.jump_magnitude, 0.0, 100.0, "length of a jump's offset (m)");
  n.jump_duration =
      p.declareDouble("realism.nav.jump_duration", n.jump_duration, 0.0, 600.0, "time a jump lasts (s)");
  n.rate_hz = p.declareDouble("realism.nav.rate_hz", n.rate_hz, 0.0, 1000.0,
                              "/odom output rate (Hz); 0: every odometry tick (odom.rate_hz)");
  n.delay = p.declareDouble("realism.nav.delay", n.delay, 0.0, 5.0,
                            "s from a measurement (its stamp) to its delivery on /odom");
}

void readLidar(params::Parameters& p, LidarErrorSpec& l) {
  l.dropout_probability = p.declareDouble("realism.lidar.dropout_probability", l.dropout_probability, 0.0, 1.0,
                                          "chance a return is lost (+inf), own stream");
  l.spray_probability = p.declareDouble("realism.lidar.spray_probability", l.spray_probability, 0.0, 1.0,
                                        "chance a ray sees a spurious near return (spray, rain)");
  l.spray_max_range = p.declareDouble("realism.lidar.spray_max_range", l.spray_max_range, 0.0, 100.0,
                                      "spray returns are uniform in [lidar.range_min, this] (m)");
  const auto m = p.declareDoubleList("realism.lidar.mount_error", {l.mount_error.x, l.mount_error.y, l.mount_error.psi},
                                     3, -10.0, 10.0,
                                     "[x m, y m, yaw rad] of the true mount against lidar.mount; not on /tf_static");
  l.mount_error = {m[0], m[1], m[2]};
  l.latency = p.declareDouble("realism.lidar.latency", l.latency, 0.0, 5.0,
                              "s from the scan's first ray (header stamp) to its publication");
  l.motion_distortion = p.declareBool("realism.lidar.motion_distortion", l.motion_distortion,
                                      "each ray at the pose of its own time in the sweep (needs latency >= sweep)");
}

}  // namespace realism_presets

const std::vector<std::string>& realismPresetNames() {
  static const std::vector<std::string> names{"none", "moderate", "harsh"};
  return names;
}

RealismConfig realismPreset(const std::string& name) {
  if (name == "none") return RealismConfig{};
  if (name == "moderate") return realism_presets::moderate();
  if (name == "harsh") return realism_presets::harsh();
  throw std::invalid_argument("realism preset '" + name + "': expected none, moderate or harsh");
}

RealismConfig realismConfigFromParameters(params::Parameters& p) {
  const std::string name = p.declareString("realism.preset", "none", realismPresetNames(),
                                           "realism preset (docs/realism.md): none, moderate or harsh; every "
                                           "realism.* key, odometry.*_sigma and lidar.model default to its values");
  RealismConfig c = realismPreset(name);
  realism_presets::readMismatch(p, c.mismatch);
  realism_presets::readActuators(p, c.actuators);
  realism_presets::readNav(p, c.nav);
  realism_presets::readLidar(p, c.lidar);
  return c;
}

}  // namespace berth::sim
