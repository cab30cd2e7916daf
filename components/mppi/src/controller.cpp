#include "berth/mppi/controller.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace berth::mppi {

Controller::Controller(ControllerConfig config, const VesselParams& vessel, const ThrusterLayout& layout,
                       const Footprint& footprint)
    : config_(std::move(config)),
      vessel_(vessel),
      layout_(layout),
      footprint_(footprint),
      optimizer_(config_.optimizer, config_.critics, vessel, layout, footprint),
      observer_({config_.supervisor.disturbance_observer, config_.supervisor.observer_time_constant,
                 config_.supervisor.observer_max_force, 2.0, 10},
                vessel, layout),
      waves_(config_.waves),
      deadband_(config_.deadband),
      latency_(config_.latency, vessel, layout, config_.optimizer.dt),
      filter_(config_.filter),
      dock_filter_(config_.filter),
      explore_({config_.supervisor.explore_along, config_.supervisor.explore_out, config_.supervisor.explore_reached,
                config_.supervisor.explore_axis}) {}

void Controller::setThrusterHealth(const ThrusterHealth& health) {
  health_ = health;
  optimizer_.setThrusterHealth(health);
}

PredictedState Controller::prepare(const VesselState& measured, const Thrusts& actual_thrust, std::uint64_t cycle) {
  const double dt = config_.optimizer.dt;
  cycle_time_ = double(cycle) * dt;
  if (!latency_.active()) {
    const Thrusts a = health_.apply(actual_thrust);
    observer_.update(measured, prev_actual_, a, dt);
    prev_actual_ = a;
    addWaveSample();
    const auto slow = slowDisturbance();
    optimizer_.setDisturbance(slow[0], slow[1], slow[2]);
    return {measured, a};
  }
  // The thrust believed at the measurement time (the commands act D after their cycle), then the
  // state and thrust D later, where the command computed now starts to act.
  if (latency_fresh_) {
    latency_.reset(actual_thrust);
    latency_fresh_ = false;
  }
  const Thrusts a = latency_.advanceTo(cycle_time_, health_);
  observer_.update(measured, prev_actual_, a, dt);
  prev_actual_ = a;
  addWaveSample();
  const auto slow = slowDisturbance();
  optimizer_.setDisturbance(slow[0], slow[1], slow[2]);
  const std::array<double, 3> over = disturbanceOver(cycle_time_, latency_.settings().total());
  return latency_.predict(measured, health_, over[0], over[1], over[2]);
}

void Controller::addWaveSample() {
  if (!waves_.enabled() || !observer_.hasSample()) return;
  const auto& d = observer_.lastSample();  // the force over the period that ended at the measurement
  waves_.add(cycle_time_ - 0.5 * config_.optimizer.dt, d[0], d[1], d[2]);
}

std::array<double, 3> Controller::disturbanceOver(double t, double span) const {
  if (!waves_.enabled()) return {observer_.fx(), observer_.fy(), observer_.n()};
  return waves_.forecast(t + 0.5 * span);
}

std::array<double, 3> Controller::slowDisturbance() const {
  if (!waves_.enabled()) return {observer_.fx(), observer_.fy(), observer_.n()};
  return waves_.mean();
}

Thrusts Controller::waveFeedForward(double psi) const {
  if (!waves_.enabled()) return {};
  // The command computed now acts from its cycle + the command latency, through the drives' lag:
  // aim it at the wave force a lag later. The slow part stays with the rollouts.
  double lag = 0.0;
  for (const auto& th : layout_.thrusters) lag += 0.25 * th.time_constant;
  const auto f = waves_.forecast(cycle_time_ + latency_.settings().total() + 0.5 * config_.optimizer.dt + lag);
  const auto m = waves_.mean();
  const double fx = f[0] - m[0], fy = f[1] - m[1], n = f[2] - m[2];
  const double c = std::cos(psi), s = std::sin(psi);
  return allocate(Eigen::Vector3d(-(c * fx + s * fy), -(c * fy - s * fx), -n), false);
}

void Controller::reset() {
  resume();
  optimizer_.restart();
  dock_filter_.reset();
  latency_ = LatencyCompensator(config_.latency, vessel_, layout_, config_.optimizer.dt);
  last_cycle_ = 0;
  predicted_ = {};
  ff_fx_ = ff_fy_ = ff_n_ = 0.0;
  cycle_time_ = 0.0;
  explore_.reset();
  latched_ = false;
}

void Controller::resume() {
  observer_.reset();
  waves_.reset();
  deadband_.reset();
  latency_fresh_ = true;
  filter_.reset();
  prev_actual_ = {};
  was_exploring_ = false;
  have_command_ = false;
  was_docking_ = false;
  last_command_ = {};
  wave_ff_ = {};
  planned_ = {};
  has_planned_ = false;
  optimizer_.reset(last_command_);
}

Thrusts Controller::rateLimited(const Thrusts& command) const {
  Thrusts out = layout_.saturate(command);
  const double step = config_.optimizer.thrust_rate_limit * config_.optimizer.dt;
  if (step > 0.0 && have_command_) {
    for (int j = 0; j < 4; ++j) out[j] = std::clamp(out[j], last_command_[j] - step, last_command_[j] + step);
  }
  return out;
}

Thrusts Controller::holdCommand(const VesselState& s, double yaw_rate) const {
  const auto& sv = config_.supervisor;
  // Damp the translation to zero and track the yaw rate (damping feed-forward + P).
  const Eigen::Vector3d tau(-sv.hold_gain_surge * s.u, -sv.hold_gain_sway * s.v,
                            vessel_.d33 * yaw_rate + sv.hold_gain_yaw * (yaw_rate - s.r));
  return health_.apply(rateLimited(allocate(tau, true)));
}

Thrusts Controller::allocate(const Eigen::Vector3d& tau, bool with_stuck) const {
  Eigen::Matrix<double, 3, 4> b = layout_.allocationMatrix();
  Eigen::Vector3d rest = tau;
  for (int j = 0; j < 4; ++j) {  // a failed thruster's stuck thrust is given; the others make the rest
    if (!health_.failed[j]) continue;
    if (with_stuck) rest -= b.col(j) * health_.stuck[j];
    b.col(j).setZero();
  }
  const Eigen::Vector4d f = b.transpose() * (b * b.transpose()).ldlt().solve(rest);  // least-norm allocation
  return {f[0], f[1], f[2], f[3]};
}

void Controller::feedForwardDisturbance(double psi) {
  // The rollouts' disturbance (the wave predictor's mean when on): its change since the last cycle.
  const auto d = slowDisturbance();
  const double dfx = d[0] - ff_fx_, dfy = d[1] - ff_fy_, dn = d[2] - ff_n_;
  ff_fx_ = d[0];
  ff_fy_ = d[1];
  ff_n_ = d[2];
  if (!config_.supervisor.observer_feedforward) return;
  const double c = std::cos(psi), s = std::sin(psi);
  // The change of the world-frame estimate in the body frame, countered by the thrusters.
  const Eigen::Vector3d tau(-(c * dfx + s * dfy), -(c * dfy - s * dfx), -dn);
  optimizer_.addToNominal(allocate(tau, false));
}

bool Controller::vantagePoint(const VesselState& s, const DockEstimate& seen, DockEstimate& goal) {
  Pose2 v;
  if (!explore_.next({s.x, s.y}, seen.observed_walls, v)) return false;
  goal.valid = true;
  goal.dock = v;
  goal.entry = v.position();
  goal.walls = seen.observed_walls;
  goal.age = 0.0;
  return true;
}

ControlResult Controller::compute(const VesselState& raw, const Thrusts& actual_measured,
                                  const DockEstimate& raw_dock, std::uint64_t cycle) {
  const auto t0 = std::chrono::steady_clock::now();
  ControlResult res;
  const double since = have_command_ ? double(cycle - last_cycle_) * config_.optimizer.dt : 0.0;
  if (!have_command_) {
    last_command_ = actual_measured;
    have_command_ = true;
  }
  last_cycle_ = cycle;
  const VesselState measured = filter_.update(raw, since);
  const DockEstimate dock = dock_filter_.update(raw_dock, since);
  const auto& sv = config_.supervisor;
  PredictedState start = prepare(measured, actual_measured, cycle);
  // The rollouts follow MPPI's commands alone: the last wave feed-forward leaves the thrust they start from.
  for (int j = 0; j < 4; ++j) start.actual[j] -= wave_ff_[j];
  const VesselState& state = start.state;
  const Thrusts& actual_thrust = start.actual;
  predicted_ = state;
  const bool usable = dock.valid && dock.age <= sv.max_estimate_age;
  DockEstimate explore_goal;
  const bool explore = !usable && !latched_ && sv.explore && vantagePoint(state, dock, explore_goal);
  if (!usable && !explore) {
    res.mode = latched_ ? ControlMode::kHold : ControlMode::kSearch;
    res.thrusts = holdCommand(state, latched_ ? 0.0 : sv.search_yaw_rate);
    was_docking_ = false;
  } else if (explore) {
    // Drive to the vantage point with the same optimizer: goal = vantage pose, walls = what was
    // seen (clearance), no entrance phase. The perception takes over once it sees the dock.
    if (was_docking_ || !was_exploring_) optimizer_.reset(last_command_);
    was_docking_ = false;
    const DockContext ctx = makeDockContext(explore_goal, true);
    optimizer_.optimize(state, actual_thrust, last_command_, ctx, cycle, 1.0f);
    res.mode = ControlMode::kExplore;
    res.thrusts = health_.apply(rateLimited(optimizer_.firstCommand()));
    res.best_cost = optimizer_.bestCost();
    res.lambda = optimizer_.lambda();
    res.ess_fraction = optimizer_.essFraction();
    res.optimal_trajectory = optimizer_.rolloutNominal(state, actual_thrust);
  } else {
    fillDocking(state, actual_thrust, dock, cycle, res);
  }
  was_exploring_ = explore;
  res.entrance_latched = latched_;
  // MPPI's own sequence (and the rate limit) goes on from its command, without the wave
  // feed-forward and the dead-band rounding; the drives get both.
  last_command_ = has_planned_ ? planned_ : res.thrusts;
  if (!has_planned_) wave_ff_ = {};
  has_planned_ = false;
  res.thrusts = deadband_.apply(res.thrusts, health_.failed);
  if (latency_.active()) latency_.record(double(cycle) * config_.optimizer.dt, res.thrusts);
  res.compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

void Controller::fillDocking(const VesselState& state, const Thrusts& actual_thrust, const DockEstimate& dock,
                             std::uint64_t cycle, ControlResult& res) {
  const auto& sv = config_.supervisor;
  if (!was_docking_) {
    optimizer_.reset(last_command_);  // no stale warm start after a pause
    const auto d = slowDisturbance();  // in last_command_ already
    ff_fx_ = d[0], ff_fy_ = d[1], ff_n_ = d[2];
  } else {
    feedForwardDisturbance(state.psi);
  }
  was_docking_ = true;
  if (!latched_) {
    const double de = std::hypot(state.x - dock.entry.x(), state.y - dock.entry.y());
    const double he = std::abs(wrapAngle(state.psi - dock.dock.psi - dock.berthed_heading_offset));
    // Open water (no walls): nothing to go around, head for the goal at once.
    if (dock.walls.empty() || (de < sv.latch_radius && he < sv.latch_heading)) latched_ = true;
  }
  const DockContext ctx = makeDockContext(dock, latched_);
  float noise_scale = 1.0f;
  const auto& o = config_.optimizer;
  if (latched_ && o.noise_min_scale < 1.0) {
    const double d = std::hypot(state.x - dock.dock.x, state.y - dock.dock.y);
    noise_scale = float(std::clamp(d / o.noise_scale_distance, o.noise_min_scale, 1.0));
  }
  optimizer_.optimize(state, actual_thrust, last_command_, ctx, cycle, noise_scale);
  res.mode = ControlMode::kDocking;
  res.thrusts = health_.apply(rateLimited(optimizer_.firstCommand()));
  if (waves_.enabled()) {
    // MPPI plans against the slow disturbance; the wave feed-forward comes on top of its command.
    planned_ = res.thrusts;
    wave_ff_ = waveFeedForward(state.psi);
    Thrusts sum{};
    for (int j = 0; j < 4; ++j) sum[j] = planned_[j] + wave_ff_[j];
    res.thrusts = health_.apply(layout_.saturate(sum));
    has_planned_ = true;
  }

  res.best_cost = optimizer_.bestCost();
  res.lambda = optimizer_.lambda();
  res.ess_fraction = optimizer_.essFraction();
  res.optimal_trajectory = optimizer_.rolloutNominal(state, actual_thrust);
  const int n = std::min(o.visualization_samples, optimizer_.samples());
  res.samples.reserve(n);
  for (int i = 0; i < n; ++i) {
    const int k = int((std::int64_t(i) * optimizer_.samples()) / std::max(n, 1));
    res.samples.push_back({optimizer_.rolloutSample(state, actual_thrust, k), double(optimizer_.costs()[k])});
  }
}

}  // namespace berth::mppi
