// Closed loop of the MPPI library against an imperfect plant (a library-level stand-in for
// berth_sim's realism presets, docs/realism.md): the plant's mass/damping scaled against the
// model, a slower thruster lag, a command latency, odometry delivered late with white noise and a
// constant bias, a constant world-frame force (current + wind) and a thruster that fails at a
// given time (stuck at a value; 0: stuck at zero). The controller is told the failure
// `report_delay` after it begins. Every random draw comes from `seed`. The outcome uses
// berth_sim's docking test: within 0.1 m, 2 deg, 0.02 m/s, 0.02 rad/s for 10 s, errors against the truth.
#pragma once

#include "closed_loop.hpp"

#include <deque>
#include <random>

namespace berth::mppi::loop {

struct Realism {
  double mass_factor = 1.0, damping_factor = 1.0;  ///< plant / model
  double lag_factor = 1.0;                         ///< plant thruster lag / modelled lag
  double command_latency = 0.0;                    ///< s, command -> the drives act
  double odom_delay = 0.0;                         ///< s, measurement -> delivered
  double sigma_pos = 0.0, sigma_psi = 0.0;         ///< white odometry noise (m, rad)
  double bias_x = 0.0, bias_y = 0.0, bias_psi = 0.0;
  double force_x = 0.0, force_y = 0.0;             ///< N, world frame
  double gust_sigma = 0.0, gust_time_constant = 5.0;  ///< Gauss-Markov gusts per world axis (N, s)
  /// Waves as berth_sim makes them: three sinusoids of this amplitude (N) at 0.8, 1.0, 1.2 times
  /// `wave_period` along `wave_direction` (world), a yaw moment of `wave_yaw` N m each, phases from the seed.
  double wave_amplitude = 0.0, wave_period = 3.0, wave_direction = 0.7853981633974483, wave_yaw = 0.05;
  int failed = -1;                                 ///< thruster that fails (-1: none)
  double fail_time = 0.0, stuck = 0.0;
  double report_delay = 0.3;
  double deadband = 0.0;                           ///< N, a smaller command gives no thrust
  std::array<double, 4> gain{1.0, 1.0, 1.0, 1.0};  ///< plant thrust / command
  double dock_sigma_pos = 0.0, dock_sigma_psi = 0.0;  ///< white noise of each new dock estimate (every 0.2 s)
  bool tell_controller = true;                     ///< pass the failure to Controller::setThrusterHealth
  std::uint32_t seed = 1;
};

struct RealismResult {
  bool contact = false, docked = false;
  double docked_time = -1.0;
  double pos_err = 0, head_err_deg = 0, speed = 0;
};

inline RealismResult runRealism(const ControllerConfig& cfg, VesselState s, const DockEstimate& dock, double seconds,
                                const Realism& re) {
  const VesselParams model;
  VesselParams plant = model;
  plant.m11 *= re.mass_factor, plant.m22 *= re.mass_factor, plant.m33 *= re.mass_factor;
  plant.d11 *= re.damping_factor, plant.d22 *= re.damping_factor, plant.d33 *= re.damping_factor;
  const ThrusterLayout model_layout = ThrusterLayout::vesselDefault();
  ThrusterLayout plant_layout = model_layout;
  for (auto& t : plant_layout.thrusters) t.time_constant *= re.lag_factor;
  Controller ctrl(cfg, model, model_layout);
  std::mt19937 rng(re.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Footprint fp;
  Thrusts actual{}, believed{};
  std::deque<std::pair<double, Thrusts>> commands;  // (time it acts, command)
  std::deque<std::pair<double, VesselState>> odom;  // (delivery time, measurement)
  Thrusts acting{};
  DockEstimate seen = dock;
  double gx = re.gust_sigma * n01(rng), gy = re.gust_sigma * n01(rng);
  const double ga = std::exp(-0.01 / re.gust_time_constant), gb = re.gust_sigma * std::sqrt(1.0 - ga * ga);
  double wave_phase[3], wave_yaw_phase[3];
  std::mt19937 wave_rng(re.seed + 977u);  // its own stream: the other draws stay as they were
  for (int k = 0; k < 3; ++k) {
    wave_phase[k] = 2.0 * M_PI * std::uniform_real_distribution<double>(0.0, 1.0)(wave_rng);
    wave_yaw_phase[k] = 2.0 * M_PI * std::uniform_real_distribution<double>(0.0, 1.0)(wave_rng);
  }
  RealismResult r;
  double hold_start = -1.0;
  const int steps = int(std::lround(seconds / 0.01));
  for (int i = 0; i <= steps; ++i) {
    const double t = i * 0.01;
    if (i % 10 == 0) {  // measure on the control grid
      VesselState m = s;
      m.x += re.bias_x + re.sigma_pos * n01(rng);
      m.y += re.bias_y + re.sigma_pos * n01(rng);
      m.psi += re.bias_psi + re.sigma_psi * n01(rng);
      odom.push_back({t + re.odom_delay, m});
    }
    while (!odom.empty() && odom.front().first <= t + 1e-9) {  // delivered: the controller answers
      const std::uint64_t cycle = std::uint64_t(std::llround((odom.front().first - re.odom_delay) / 0.1));
      if (re.failed >= 0 && re.tell_controller && t >= re.fail_time + re.report_delay) {
        ThrusterHealth h;
        h.failed[std::size_t(re.failed)] = true;
        h.stuck[std::size_t(re.failed)] = re.stuck;
        ctrl.setThrusterHealth(h);
      }
      if (cycle % 2 == 0 && (re.dock_sigma_pos > 0.0 || re.dock_sigma_psi > 0.0)) {  // a new scan's estimate
        const Vec2 off{re.dock_sigma_pos * n01(rng), re.dock_sigma_pos * n01(rng)};
        const double dpsi = re.dock_sigma_psi * n01(rng);
        seen = dock;
        seen.dock = {dock.dock.x + off.x(), dock.dock.y + off.y(), dock.dock.psi + dpsi};
        seen.entry = dock.entry + off;
        for (auto& w : seen.walls) w = {w.a + off, w.b + off};
      }
      const auto res = ctrl.compute(odom.front().second, believed, seen, cycle);
      model_layout.updateActual(believed, res.thrusts, 0.1);
      commands.push_back({t + re.command_latency, res.thrusts});
      odom.pop_front();
    }
    while (!commands.empty() && commands.front().first <= t + 1e-9) {
      acting = commands.front().second;
      commands.pop_front();
    }
    if (i == steps) break;
    Thrusts drive = acting;
    for (int j = 0; j < 4; ++j) drive[j] = std::abs(acting[j]) < re.deadband ? 0.0 : acting[j] * re.gain[j];
    plant_layout.updateActual(actual, drive, 0.01);
    if (re.failed >= 0 && t >= re.fail_time) actual[std::size_t(re.failed)] = re.stuck;
    gx = ga * gx + gb * n01(rng);
    gy = ga * gy + gb * n01(rng);
    double along = 0.0, wave_n = 0.0;
    for (int k = 0; re.wave_amplitude > 0.0 && k < 3; ++k) {
      const double w = 2.0 * M_PI / (re.wave_period * (0.8 + 0.2 * k));
      along += re.wave_amplitude * std::sin(w * t + wave_phase[k]);
      wave_n += re.wave_yaw * std::sin(w * t + wave_yaw_phase[k]);
    }
    const double c = std::cos(s.psi), sn = std::sin(s.psi);
    const double wx = re.force_x + gx + along * std::cos(re.wave_direction);
    const double wy = re.force_y + gy + along * std::sin(re.wave_direction);
    const BodyForce f = plant_layout.toBodyForce(actual);
    vesselStepRk4(plant, s, BodyForce{f.X + c * wx + sn * wy, f.Y + c * wy - sn * wx, f.N + wave_n}, 0.01);
    if (hullTouchesWalls({s.x, s.y, s.psi}, fp, dock.walls)) r.contact = true;
    r.pos_err = std::hypot(s.x - dock.dock.x, s.y - dock.dock.y);
    r.head_err_deg = std::abs(radToDeg(wrapAngle(s.psi - dock.dock.psi)));
    r.speed = std::hypot(s.u, s.v);
    const bool within = r.pos_err <= 0.1 && r.head_err_deg <= 2.0 && r.speed <= 0.02 && std::abs(s.r) <= 0.02;
    if (!within) hold_start = -1.0;
    if (within && hold_start < 0) hold_start = t + 0.01;
    if (within && !r.docked && t + 0.01 - hold_start >= 10.0 - 1e-9) {
      r.docked = true;
      r.docked_time = hold_start;
      break;  // berth_sim ends the episode here
    }
  }
  return r;
}

}  // namespace berth::mppi::loop
