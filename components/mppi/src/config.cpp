#include "berth/mppi/critics/critic_set.hpp"
#include "berth/mppi/models/control_result.hpp"
#include "berth/mppi/models/controller_config.hpp"
#include "berth/mppi/models/dock.hpp"

#include <algorithm>
#include <cmath>

#ifndef BERTH_CONFIG_DIR
#define BERTH_CONFIG_DIR "config"
#endif

namespace berth::mppi {

const char* toString(ControlMode m) {
  switch (m) {
    case ControlMode::kDocking: return "docking";
    case ControlMode::kSearch: return "search";
    case ControlMode::kHold: return "hold";
    case ControlMode::kExplore: return "explore";
  }
  return "?";
}

std::string defaultConfigFile(Profile profile) {
  return std::string(BERTH_CONFIG_DIR) + (profile == Profile::kPaper ? "/berth_mppi_paper.yaml" : "/berth_mppi.yaml");
}

namespace {

// The controller's keys, one group per settings struct (controllerConfigFromParameters declares
// them in this order).
void readOptimizerSettings(params::Parameters& p, bool paper, OptimizerSettings& o) {
  o.samples = int(p.declareInt("mppi.samples", paper ? 500 : 2048, 1, 1 << 20, "K, sampled sequences (rounded up to 16)"));
  o.horizon = int(p.declareInt("mppi.horizon", paper ? 30 : 64, 1, 10000, "T, steps"));
  o.dt = p.declareDouble("mppi.dt", 0.1, 1e-3, 10.0, "step (s); also the control period");
  o.iterations = int(p.declareInt("mppi.iterations", 1, 1, 100, "MPPI updates per cycle"));
  o.threads = int(p.declareInt("mppi.threads", 1, 1, 256, "rollout threads (caller included)"));
  o.seed = std::uint64_t(p.declareInt("mppi.seed", 1, 0, std::int64_t(1) << 62, "noise key"));
  o.lambda = p.declareDouble("mppi.lambda", 0.1, 1e-9, 1e9, "temperature (start value if adaptive)");
  o.adaptive_lambda = p.declareBool("mppi.adaptive_lambda", !paper, "pick lambda per cycle for the target ESS");
  o.target_ess_fraction = p.declareDouble("mppi.target_ess_fraction", 0.05, 1e-4, 1.0, "target ESS / K");
  o.lambda_min = p.declareDouble("mppi.lambda_min", 1e-3, 1e-9, 1e9, "adaptive lambda lower bound");
  o.lambda_max = p.declareDouble("mppi.lambda_max", 1e4, 1e-9, 1e12, "adaptive lambda upper bound");
  const double def_std = paper ? std::sqrt(6.0) : 2.0;
  const auto ns = p.declareDoubleList("mppi.noise_std", {def_std, def_std, def_std, def_std}, 4, 0.0, 100.0,
                                      "noise standard deviation per thruster (N); paper: sqrt(6)");
  std::copy(ns.begin(), ns.end(), o.noise_std.begin());
  o.noise_min_scale = p.declareDouble("mppi.noise_min_scale", paper ? 1.0 : 0.15, 0.0, 1.0,
                                      "noise factor at the berth after the entry latch");
  o.noise_scale_distance = p.declareDouble("mppi.noise_scale_distance", 1.5, 1e-3, 1e3,
                                           "distance to the berth below which the noise shrinks (m)");
  o.control_cost_gamma = p.declareDouble("mppi.control_cost_gamma", paper ? 0.0 : 0.05, 0.0, 1e6,
                                         "gamma of gamma u^T Sigma^-1 eps");
  o.nominal_samples = int(p.declareInt("mppi.nominal_samples", paper ? 0 : 1, 0, 1 << 20, "samples kept at the nominal"));
  o.zero_samples = int(p.declareInt("mppi.zero_samples", paper ? 0 : 1, 0, 1 << 20, "samples kept at zero thrust"));
  o.thrust_rate_limit = p.declareDouble("mppi.thrust_rate_limit", paper ? 0.0 : 30.0, 0.0, 1e6,
                                        "max |d command / dt| (N/s); 0: unlimited");
  o.smoothing = p.declareBool("mppi.smoothing.enabled", !paper, "Savitzky-Golay smoothing of the sequence");
  o.smoothing_window = int(p.declareInt("mppi.smoothing.window", 9, 3, 101, "odd window length"));
  o.smoothing_order = int(p.declareInt("mppi.smoothing.order", 2, 0, 10, "polynomial order"));
  o.visualization_samples = int(p.declareInt("mppi.visualization_samples", 16, 0, 4096, "sampled trajectories returned"));
}

void readSupervisorSettings(params::Parameters& p, bool paper, SupervisorSettings& sv) {
  sv.max_estimate_age = p.declareDouble("supervisor.max_estimate_age", 1.0, 0.0, 1e3, "older dock estimates are ignored (s)");
  sv.search_yaw_rate = p.declareDouble("supervisor.search_yaw_rate", 0.15, -2.0, 2.0, "yaw rate while searching (rad/s)");
  sv.explore = p.declareBool("supervisor.explore", !paper,
                             "without an estimate, drive to a vantage point beyond an observed wall's end");
  sv.explore_along = p.declareDouble("supervisor.explore_along", 2.5, 0.0, 50.0, "vantage beyond the wall end (m)");
  sv.explore_out = p.declareDouble("supervisor.explore_out", 2.0, 0.5, 50.0, "vantage out from the wall line (m)");
  sv.explore_reached = p.declareDouble("supervisor.explore_reached", 0.6, 0.05, 10.0,
                                       "vantage reached within (m); then the other end is tried");
  sv.explore_axis = p.declareBool("supervisor.explore_axis", false,
                                  "two walls seen that could be a slip's sides: look along their mid-line from beyond "
                                  "an end (for perception's template.estimate_size)");
  sv.disturbance_observer = p.declareBool("supervisor.disturbance_observer", !paper,
                                         "estimate the external force (current, wind) and roll it out (integral action)");
  sv.observer_time_constant = p.declareDouble("supervisor.observer_time_constant", 1.0, 0.1, 100.0,
                                              "disturbance estimate low-pass time constant (s)");
  sv.observer_max_force = p.declareDouble("supervisor.observer_max_force", 5.0, 0.0, 100.0,
                                          "disturbance estimate clamp (N)");
  sv.observer_feedforward = p.declareBool("supervisor.observer_feedforward", false,
                                          "add the allocation of each change of the disturbance estimate to the warm start");
  sv.hold_gain_surge = p.declareDouble("supervisor.hold_gain_surge", 20.0, 0.0, 1e4, "N per m/s");
  sv.hold_gain_sway = p.declareDouble("supervisor.hold_gain_sway", 30.0, 0.0, 1e4, "N per m/s");
  sv.hold_gain_yaw = p.declareDouble("supervisor.hold_gain_yaw", 4.0, 0.0, 1e4, "N m per rad/s");
  sv.latch_radius = p.declareDouble("supervisor.latch_radius", 0.5, 0.0, 100.0, "entry reached within (m)");
  sv.latch_heading = p.declareDouble("supervisor.latch_heading", paper ? M_PI : 0.35, 0.0, M_PI,
                                     "entry latch also needs |heading error| below (rad)");
}

void readLatencySettings(params::Parameters& p, LatencySettings& lt) {
  lt.odometry_delay = p.declareDouble("latency.odometry_delay", 0.0, 0.0, 2.0,
                                      "odometry stamp -> delivery (s); the rollouts start after the known delays");
  lt.command_latency = p.declareDouble("latency.command_latency", 0.0, 0.0, 2.0,
                                       "command sent -> the thrusters act on it (s)");
  lt.substeps = int(p.declareInt("latency.substeps", 10, 1, 1000, "integration steps per control period of the prediction"));
}

void readWaveSettings(params::Parameters& p, WavePredictorSettings& w) {
  w.enabled = p.declareBool("waves.enabled", false,
                            "forecast a periodic disturbance (waves) from the observer's samples and roll it out");
  w.order = int(p.declareInt("waves.order", 32, 1, 128, "autoregressive order of the forecast (lags of one control period)"));
  w.memory = p.declareDouble("waves.memory", 20.0, 1.0, 600.0, "time constant of the fit's forgetting (s)");
  w.ridge = p.declareDouble("waves.ridge", 1e-4, 0.0, 100.0, "regularisation of the coefficients (relative to the force's power)");
  w.warmup = p.declareDouble("waves.warmup", 5.0, 0.0, 600.0, "data before the harmonic terms are used (s)");
}

void readFilterSettings(params::Parameters& p, StateFilterSettings& f) {
  f.enabled = p.declareBool("filter.enabled", false,
                            "complementary filter of the odometry's position and heading with its velocities");
  f.position_time_constant = p.declareDouble("filter.position_time_constant", 2.0, 0.01, 100.0,
                                             "position pulled to each measurement with this time constant (s)");
  f.heading_time_constant = p.declareDouble("filter.heading_time_constant", 2.0, 0.01, 100.0,
                                            "heading pulled to each measurement with this time constant (s)");
  f.gate = p.declareDouble("filter.gate", 0.15, 0.001, 100.0, "position innovation not followed beyond (m)");
  f.heading_gate = p.declareDouble("filter.heading_gate", 0.1, 0.001, 3.2, "heading innovation not followed beyond (rad)");
  f.gate_timeout = p.declareDouble("filter.gate_timeout", 3.0, 0.0, 600.0,
                                   "an innovation beyond the gate this long restarts the filter (s)");
  f.dock_time_constant = p.declareDouble("filter.dock_time_constant", 0.0, 0.0, 600.0,
                                         "dock estimate averaged with this time constant (s); 0: each estimate as is");
  f.dock_gate = p.declareDouble("filter.dock_gate", 0.3, 0.001, 100.0,
                                "a dock estimate this far from the average restarts it (m)");
}

}  // namespace

ControllerConfig controllerConfigFromParameters(params::Parameters& p) {
  ControllerConfig c;
  const std::string prof = p.declareString("profile", "berth", {"berth", "paper"}, "cost formulation and defaults");
  c.profile = prof == "paper" ? Profile::kPaper : Profile::kBerth;
  const bool paper = c.profile == Profile::kPaper;
  readOptimizerSettings(p, paper, c.optimizer);
  readSupervisorSettings(p, paper, c.supervisor);
  readLatencySettings(p, c.latency);
  readFilterSettings(p, c.filter);
  readWaveSettings(p, c.waves);
  c.deadband = p.declareDouble("compensation.deadband", 0.0, 0.0, 10.0,
                               "the drives' dead-band (N): a smaller command gives no thrust; commands are "
                               "rounded to 0 or at least this with the error carried over (0: off)");
  c.waves.max_force = c.supervisor.observer_max_force;
  c.waves.dt = c.optimizer.dt;
  c.critics = makeCritics(p, c.profile);
  const auto& o = c.optimizer;
  if (o.smoothing && (o.smoothing_window % 2 == 0 || o.smoothing_order >= o.smoothing_window)) {
    throw params::ParameterError("mppi.smoothing: window must be odd and larger than the order");
  }
  return c;
}

DockContext makeDockContext(const DockEstimate& est, bool latched) {
  DockContext d;
  d.cx = float(est.dock.x);
  d.cy = float(est.dock.y);
  d.psi = float(est.dock.psi);
  d.cos_psi = float(std::cos(est.dock.psi));
  d.sin_psi = float(std::sin(est.dock.psi));
  d.cos_berth = float(std::cos(est.dock.psi + est.berthed_heading_offset));
  d.sin_berth = float(std::sin(est.dock.psi + est.berthed_heading_offset));
  d.alongside = est.berthed_heading_offset != 0.0;
  d.ex = float(est.entry.x());
  d.ey = float(est.entry.y());
  const Vec2 e = est.dock.toLocal(est.entry);
  d.entry_xd = float(e.x());
  d.entry_yd = float(e.y());
  d.dock_wall_count = int(std::min<std::size_t>(est.walls.size(), kMaxWalls));
  d.wall_count = int(std::min<std::size_t>(est.walls.size() + est.obstacles.size(), kMaxWalls));
  float xmin = 1e30f, xmax = -1e30f, ymax = 0.0f;
  for (int i = 0; i < d.wall_count; ++i) {
    const auto& w = i < d.dock_wall_count ? est.walls[i] : est.obstacles[i - d.dock_wall_count];
    d.ax[i] = float(w.a.x());
    d.ay[i] = float(w.a.y());
    d.bx[i] = float(w.b.x());
    d.by[i] = float(w.b.y());
    if (i >= d.dock_wall_count) continue;
    for (const Vec2& q : {est.dock.toLocal(w.a), est.dock.toLocal(w.b)}) {
      xmin = std::min(xmin, float(q.x()));
      xmax = std::max(xmax, float(q.x()));
      ymax = std::max(ymax, float(std::abs(q.y())));
    }
  }
  if (d.dock_wall_count == 0) xmin = xmax = d.entry_xd;
  d.box_xmin = xmin;
  d.box_xmax = xmax;
  d.box_ymax = ymax;
  d.entrance_latched = latched;
  return d;
}

}  // namespace berth::mppi
