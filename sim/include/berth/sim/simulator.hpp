// Simulator: one vessel in one World, stepped at a fixed physics rate. No middleware: the DDS
// component wraps this (publishes scan(), odometry(), clock; feeds step()/advance() with the
// latest thrust command).
//
// One physics step (step()): actual thrusts follow the command (saturation, rate limit, lag) ->
// tau = B f + tau_d -> one RK4 step of the shared vessel model -> clearance/contact against the
// walls -> EpisodeMonitor. There are no contact forces: a contact ends the episode as
// `collision` and the physics carries on. Time is step_count * physics_dt (no drift).
//
// Randomness: reset(start, seed) reseeds everything (LiDAR noise, odometry noise, disturbance),
// each from its own stream of `seed`, so the same seed and commands give byte-identical CSV.
// The per-step path, scan() (after its first call) and appendTrajectoryCsvRow() into a
// reserved string do not allocate.
//
// Thruster defaults: ThrusterLayout::vesselDefault() (berth/core/thrusters.hpp).
//
// Realism (config.realism, berth/sim/realism.hpp): with every part off (preset none) each path
// is the one without realism, bit for bit. Otherwise reset() draws the plant (mismatch) and the
// actuators' gains and failure; step() runs the ActuatorModel and integrates the plant;
// odometryTick() passes the odometry through the NavErrorModel; scanAt() takes a LidarRealism
// scan from the pose history.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/sim/actuators.hpp"
#include "berth/sim/collision.hpp"
#include "berth/sim/disturbance.hpp"
#include "berth/sim/episode.hpp"
#include "berth/sim/lidar.hpp"
#include "berth/sim/lidar_realism.hpp"
#include "berth/sim/nav_errors.hpp"
#include "berth/sim/realism.hpp"
#include "berth/core/rng.hpp"
#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"
#include "berth/sim/world.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace berth::params {
class Parameters;
}

namespace berth::sim {

/// Gaussian noise on the reported odometry (true state + noise); 0 disables each part.
struct OdometryNoise {
  double position = 0.0;  ///< m
  double heading = 0.0;   ///< rad
  double velocity = 0.0;  ///< m/s, on u and v
  double yaw_rate = 0.0;  ///< rad/s
};

struct SimulatorConfig {
  double physics_dt = 0.01;  ///< s
  VesselParams vessel;
  ThrusterLayout thrusters = ThrusterLayout::vesselDefault();
  Footprint footprint;
  World world = World::paper();
  LidarSpec lidar;
  DisturbanceSpec disturbance;
  EpisodeConfig episode;
  std::uint64_t seed = 1;
  OdometryNoise odometry_noise;
  RealismConfig realism;
};

class Simulator {
 public:
  /// Throws std::invalid_argument for a world without a dock or a non-positive physics_dt.
  explicit Simulator(SimulatorConfig config);

  /// Restarts at `start` at rest, time 0, actual thrusts 0, reseeded with config().seed / `seed`.
  void reset(const Pose2& start);
  void reset(const Pose2& start, std::uint64_t seed);
  /// Replaces the disturbance (reset with the current seed now and at every reset()).
  void setDisturbance(std::unique_ptr<Disturbance> d);

  /// One physics step with `command` (N per thruster; saturated here).
  void step(const Thrusts& command);
  /// round(duration / physics_dt) steps with the command held; counts as one control step.
  void advance(double duration, const Thrusts& command);
  /// Reports a new controller command for thrust_smoothness (advance() does it itself).
  void recordControlStep(const Thrusts& command) { episode_.recordControlStep(command); }

  double time() const { return static_cast<double>(steps_) * config_.physics_dt; }
  std::int64_t stepCount() const { return steps_; }
  const VesselState& state() const { return state_; }
  Pose2 pose() const { return {state_.x, state_.y, wrapAngle(state_.psi)}; }
  const Thrusts& commandedThrusts() const { return command_; }
  const Thrusts& actualThrusts() const { return actual_; }
  const BodyForce& disturbanceForce() const { return tau_d_; }
  double clearance() const { return clearance_; }
  bool contact() const { return contact_; }
  const EpisodeMonitor& episode() const { return episode_; }
  EpisodeMonitor& episode() { return episode_; }
  const SimulatorConfig& config() const { return config_; }
  const World& world() const { return config_.world; }

  /// A LiDAR scan at the current pose (noise from the LiDAR stream).
  void scan(std::vector<float>& ranges);
  /// The true state plus odometry noise (psi wrapped), drawn from the odometry stream.
  VesselState odometry();

  /// One odometry tick at time(): appends to `due` the samples to publish now (stamp, state).
  /// Without navigation errors that is (time(), odometry()); with them the NavErrorModel decides.
  void odometryTick(std::vector<NavSample>& due);
  /// True when the LiDAR has realism errors: scans come from scanAt().
  bool lidarRealism() const { return config_.realism.lidar.active(); }
  /// The realism scan whose first ray was taken at `stamp` (<= time()).
  void scanAt(double stamp, std::vector<float>& ranges);
  double lidarTimeIncrement() const { return lidar_realism_.timeIncrement(); }
  /// The vessel being simulated this episode (vessel.* with the drawn mismatch).
  const VesselParams& plant() const { return plant_; }
  const ActuatorModel& actuators() const { return actuators_; }
  const NavErrorModel& navigation() const { return nav_; }

  /// time,x,y,psi,u,v,r,cmd0..cmd3,act0..act3,clearance
  static std::string trajectoryCsvHeader();
  std::string trajectoryCsvRow() const;
  /// Appends the row (with '\n') to `out`.
  void appendTrajectoryCsvRow(std::string& out) const;

 private:
  SimulatorConfig config_;
  LidarSimulator lidar_;
  EpisodeMonitor episode_;
  std::unique_ptr<Disturbance> disturbance_;
  std::uint64_t seed_ = 0;
  Rng lidar_rng_, odom_rng_;
  std::int64_t steps_ = 0;
  VesselState state_{};
  Thrusts command_{}, actual_{};
  BodyForce tau_d_{0.0, 0.0, 0.0};
  Eigen::Matrix<double, 3, kThrusterCount> b_;
  VesselParams plant_;
  ActuatorModel actuators_;
  NavErrorModel nav_;
  LidarRealism lidar_realism_;
  PoseHistory history_;
  double clearance_ = 0.0;
  bool contact_ = false;
};

/// Reads every simulator key: vessel.{m11, m22, m33, d11, d22, d33, d11q, d22q, d33q, length,
/// beam}, thrusters.t<i>.{x, y, angle, f_min, f_max, time_constant, rate_limit} (i = 0..3),
/// physics.dt, seed, odometry.{position_sigma, heading_sigma, velocity_sigma, yaw_rate_sigma},
/// episode.{position_tolerance, heading_tolerance_deg, speed_tolerance, yaw_rate_tolerance,
/// hold_time, max_time, critical_clearance, warning_clearance}, and through worldFromParameters,
/// lidarSpecFromParameters and disturbanceSpecFromParameters the world.*, lidar.* and
/// disturbance.* keys (so do not call those again on the same Parameters), and first of all
/// realismConfigFromParameters (realism.*), whose preset gives the defaults of
/// odometry.position_sigma, odometry.heading_sigma and lidar.model. Throws params::ParameterError
/// when lidar realism asks for motion distortion with realism.lidar.latency below the sweep.
SimulatorConfig simulatorConfigFromParameters(params::Parameters& p);

}  // namespace berth::sim
