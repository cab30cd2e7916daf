#include "berth/sim/simulator.hpp"
#include "berth/core/vessel_config.hpp"

#include "berth/core/log.hpp"
#include "berth/core/parameters.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace berth::sim {

namespace {
const SimulatorConfig& checked(const SimulatorConfig& c) {
  if (!(c.physics_dt > 0.0)) throw std::invalid_argument("Simulator: physics_dt must be positive");
  if (c.world.berths.empty() || c.world.target >= c.world.berths.size()) {
    throw std::invalid_argument("Simulator: the world has no berth to judge the episode by");
  }
  return c;
}

// Poses kept for the realism scan: its latency plus the sweep, and a margin.
std::size_t historyCapacity(const SimulatorConfig& c) {
  if (!c.realism.lidar.active()) return 2;
  const double span = c.realism.lidar.latency + 1.0 / c.lidar.rate_hz;
  return static_cast<std::size_t>(std::ceil(span / c.physics_dt)) + 4;
}
}  // namespace

Simulator::Simulator(SimulatorConfig config)
    : config_((checked(config), std::move(config))),
      lidar_(config_.lidar),
      episode_(config_.episode, config_.world.targetDock(), config_.physics_dt),
      disturbance_(makeDisturbance(config_.disturbance, config_.vessel)),
      b_(config_.thrusters.allocationMatrix()),
      plant_(config_.vessel),
      actuators_(config_.thrusters, config_.realism.actuators, config_.physics_dt),
      nav_(config_.realism.nav),
      lidar_realism_(config_.lidar, config_.realism.lidar),
      history_(historyCapacity(config_)) {
  if (config_.world.any_free_target) {
    std::vector<DockSpec> docks;
    std::vector<std::string> ids;
    for (const Berth& b : config_.world.berths) {
      if (!b.occupied) docks.push_back(b.dock), ids.push_back(b.id);
    }
    episode_.judgeAnyOf(std::move(docks), std::move(ids));
  }
  reset(Pose2{});
}

void Simulator::reset(const Pose2& start) { reset(start, config_.seed); }

void Simulator::reset(const Pose2& start, std::uint64_t seed) {
  seed_ = seed;
  lidar_rng_.reseed(seed, rng_stream::kLidar);
  odom_rng_.reseed(seed, rng_stream::kOdometry);
  disturbance_->reset(seed);
  Rng mismatch(seed, rng_stream::kPlantMismatch);
  plant_ = config_.realism.mismatch.active() ? drawPlant(config_.vessel, config_.realism.mismatch, mismatch)
                                             : config_.vessel;
  actuators_.reset(seed, mismatch);
  nav_.reset(seed);
  lidar_realism_.reset(seed);
  history_.clear();
  steps_ = 0;
  state_ = {start.x, start.y, start.psi, 0.0, 0.0, 0.0};
  command_ = actual_ = Thrusts{};
  tau_d_ = {0.0, 0.0, 0.0};
  const ClearanceResult c = hullClearance(config_.footprint, pose(), config_.world);
  clearance_ = c.clearance;
  contact_ = c.contact;
  episode_.reset(state_, 0.0);
  if (lidarRealism()) history_.push(0.0, pose());
}

void Simulator::setDisturbance(std::unique_ptr<Disturbance> d) {
  disturbance_ = d ? std::move(d) : std::make_unique<NoDisturbance>();
  disturbance_->reset(seed_);
}

void Simulator::step(const Thrusts& command) {
  const double dt = config_.physics_dt;
  command_ = config_.thrusters.saturate(command);
  if (config_.realism.actuators.active()) {
    actuators_.step(time(), command_, actual_);
  } else {
    config_.thrusters.updateActual(actual_, command_, dt);
  }
  // A plain loop (built with -ffp-contract=off), not Eigen's product: fused multiply-adds leave
  // ~1e-17 N m of yaw from symmetric thrust, and straight surge is unstable (Munk moment), so
  // that residue would turn the vessel within seconds. Same bits with or without FMA hardware.
  double tau[3] = {0.0, 0.0, 0.0};
  for (int row = 0; row < 3; ++row) {
    for (int i = 0; i < kThrusterCount; ++i) tau[row] += b_(row, i) * actual_[static_cast<std::size_t>(i)];
  }
  tau_d_ = disturbance_->force(time(), state_);
  const BodyForce total{tau[0] + tau_d_.X, tau[1] + tau_d_.Y, tau[2] + tau_d_.N};
  vesselStepRk4(plant_, state_, total, dt);
  ++steps_;
  if (lidarRealism()) history_.push(time(), pose());
  const ClearanceResult c = hullClearance(config_.footprint, pose(), config_.world);
  clearance_ = c.clearance;
  contact_ = c.contact;
  episode_.update(time(), state_, actual_, clearance_, contact_);
}

void Simulator::advance(double duration, const Thrusts& command) {
  episode_.recordControlStep(command);
  const auto n = std::llround(duration / config_.physics_dt);
  for (long long i = 0; i < n; ++i) step(command);
}

void Simulator::scan(std::vector<float>& ranges) { lidar_.scan(config_.world, pose(), lidar_rng_, ranges); }

VesselState Simulator::odometry() {
  const OdometryNoise& n = config_.odometry_noise;
  VesselState s = state_;
  auto add = [this](double& v, double sigma) {
    if (sigma > 0.0) v += sigma * odom_rng_.normal();
  };
  add(s.x, n.position);
  add(s.y, n.position);
  add(s.psi, n.heading);
  add(s.u, n.velocity);
  add(s.v, n.velocity);
  add(s.r, n.yaw_rate);
  s.psi = wrapAngle(s.psi);
  return s;
}

void Simulator::odometryTick(std::vector<NavSample>& due) {
  if (!config_.realism.nav.active()) {
    due.push_back({time(), odometry()});
    return;
  }
  nav_.tick(time(), odometry());
  NavSample s;
  while (nav_.pop(time(), s)) due.push_back(s);
}

void Simulator::scanAt(double stamp, std::vector<float>& ranges) {
  lidar_realism_.scan(config_.world, history_, stamp, lidar_rng_, ranges);
}

std::string Simulator::trajectoryCsvHeader() {
  return "time,x,y,psi,u,v,r,cmd0,cmd1,cmd2,cmd3,act0,act1,act2,act3,clearance\n";
}

std::string Simulator::trajectoryCsvRow() const {
  std::string s;
  appendTrajectoryCsvRow(s);
  return s;
}

void Simulator::appendTrajectoryCsvRow(std::string& out) const {
  char buf[512];
  const double clr = std::isfinite(clearance_) ? clearance_ : -1.0;
  const int n = std::snprintf(
      buf, sizeof buf, "%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.6f\n", time(),
      state_.x, state_.y, wrapAngle(state_.psi), state_.u, state_.v, state_.r, command_[0], command_[1], command_[2],
      command_[3], actual_[0], actual_[1], actual_[2], actual_[3], clr);
  out.append(buf, static_cast<std::size_t>(std::max(n, 0)));
}

SimulatorConfig simulatorConfigFromParameters(params::Parameters& p) {
  SimulatorConfig c;
  c.realism = realismConfigFromParameters(p);
  c.odometry_noise.position = c.realism.odom_position_sigma;
  c.odometry_noise.heading = c.realism.odom_heading_sigma;
  const VesselModelConfig model = vesselModelConfigFromParameters(p, "", {c.vessel, c.thrusters, c.footprint});
  c.vessel = model.vessel;
  c.thrusters = model.thrusters;
  c.footprint = model.footprint;

  c.physics_dt = p.declareDouble("physics.dt", c.physics_dt, 1e-4, 0.1, "physics step (s)");
  c.seed = static_cast<std::uint64_t>(
      p.declareInt("seed", 1, 0, std::numeric_limits<std::int64_t>::max(), "seed of every random draw"));
  OdometryNoise& o = c.odometry_noise;
  o.position = p.declareDouble("odometry.position_sigma", o.position, 0.0, 10.0, "odometry position noise (m)");
  o.heading = p.declareDouble("odometry.heading_sigma", o.heading, 0.0, 1.0, "odometry heading noise (rad)");
  o.velocity = p.declareDouble("odometry.velocity_sigma", o.velocity, 0.0, 10.0, "odometry u, v noise (m/s)");
  o.yaw_rate = p.declareDouble("odometry.yaw_rate_sigma", o.yaw_rate, 0.0, 10.0, "odometry r noise (rad/s)");

  EpisodeConfig& e = c.episode;
  e.docked.position =
      p.declareDouble("episode.position_tolerance", e.docked.position, 0.0, 10.0, "docked: position error (m)");
  e.docked.heading_deg = p.declareDouble("episode.heading_tolerance_deg", e.docked.heading_deg, 0.0, 180.0,
                                         "docked: heading error (deg)");
  e.docked.speed = p.declareDouble("episode.speed_tolerance", e.docked.speed, 0.0, 10.0, "docked: speed (m/s)");
  e.docked.yaw_rate =
      p.declareDouble("episode.yaw_rate_tolerance", e.docked.yaw_rate, 0.0, 10.0, "docked: |yaw rate| (rad/s)");
  e.hold_time = p.declareDouble("episode.hold_time", e.hold_time, 0.0, 1e4, "docked tolerances held for (s)");
  e.max_time = p.declareDouble("episode.max_time", e.max_time, 0.1, 1e6, "timeout (s)");
  e.zones.critical =
      p.declareDouble("episode.critical_clearance", e.zones.critical, 0.0, 10.0, "critical clearance zone (m)");
  e.zones.warning =
      p.declareDouble("episode.warning_clearance", e.zones.warning, 0.0, 10.0, "warning clearance zone (m)");
  if (e.zones.warning < e.zones.critical) {
    throw params::ParameterError("parameter 'episode.warning_clearance' must be >= 'episode.critical_clearance'");
  }

  c.world = worldFromParameters(p);
  c.lidar = lidarSpecFromParameters(p, c.realism.lidar_model);
  c.disturbance = disturbanceSpecFromParameters(p);
  const LidarErrorSpec& le = c.realism.lidar;
  if (le.motion_distortion && le.latency < 1.0 / c.lidar.rate_hz - 1e-9) {
    throw params::ParameterError("parameter 'realism.lidar.latency' " + formatFixed(le.latency, 3) +
                                 ": expected >= the sweep time 1 / lidar.rate_hz = " +
                                 formatFixed(1.0 / c.lidar.rate_hz, 3) +
                                 " s when realism.lidar.motion_distortion is true (a scan is published after its last ray)");
  }
  return c;
}

}  // namespace berth::sim
