// Library-only closed loop against an imperfect plant (realism_loop.hpp), for tuning; not run by
// ctest. Usage: mppi_realism [preset=moderate|harsh|none] [seeds=N] [seconds=S] [start=front|behind]
//   [fail=J stuck=F fail_time=T] [tell=0|1] [KEY=VALUE mppi parameter overrides ...]
#include "realism_loop.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

berth::mppi::loop::Realism presetRealism(const std::string& p, std::uint32_t seed) {
  berth::mppi::loop::Realism r;
  r.seed = seed;
  if (p == "none") return r;
  const double f = p == "harsh" ? 0.35 : 0.2;
  std::mt19937 g(seed * 7919u + 3u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  r.mass_factor = 1.0 + f * u(g);
  r.damping_factor = 1.0 + f * u(g);
  r.lag_factor = p == "harsh" ? 3.0 : 2.0;
  r.command_latency = r.odom_delay = p == "harsh" ? 0.2 : 0.1;
  r.sigma_pos = p == "harsh" ? 0.05 : 0.02;
  r.sigma_psi = (p == "harsh" ? 1.0 : 0.3) * M_PI / 180.0;
  const double bp = p == "harsh" ? 0.05 : 0.02, bh = (p == "harsh" ? 0.5 : 0.2) * M_PI / 180.0;
  r.bias_x = bp * n(g), r.bias_y = bp * n(g), r.bias_psi = bh * n(g);
  r.force_x = 0.6, r.force_y = -0.4;
  r.gust_sigma = 0.5;
  r.deadband = p == "harsh" ? 0.3 : 0.1;
  const double ge = p == "harsh" ? 0.1 : 0.05;
  for (auto& gj : r.gain) gj = 1.0 + ge * u(g);
  r.dock_sigma_pos = 0.015;
  r.dock_sigma_psi = 0.1 * M_PI / 180.0;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::string preset = "moderate", start = "front";
  int seeds = 3;
  double seconds = 90.0;
  int fail = -1, tell = 1;
  double stuck = 0.0, fail_time = 15.0, dock_sigma = -1.0, deadband = -1.0, gust = -1.0, odom_sigma = -1.0, delay = -1.0, waves = -1.0;
  std::vector<std::string> overrides{"mppi.threads=2"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto eq = a.find('=');
    const std::string k = a.substr(0, eq), v = eq == std::string::npos ? "" : a.substr(eq + 1);
    if (k == "preset") preset = v;
    else if (k == "seeds") seeds = std::atoi(v.c_str());
    else if (k == "seconds") seconds = std::atof(v.c_str());
    else if (k == "start") start = v;
    else if (k == "fail") fail = std::atoi(v.c_str());
    else if (k == "stuck") stuck = std::atof(v.c_str());
    else if (k == "fail_time") fail_time = std::atof(v.c_str());
    else if (k == "tell") tell = std::atoi(v.c_str());
    else if (k == "dock_sigma") dock_sigma = std::atof(v.c_str());
    else if (k == "odom_sigma") odom_sigma = std::atof(v.c_str());
    else if (k == "gust") gust = std::atof(v.c_str());
    else if (k == "deadband") deadband = std::atof(v.c_str());
    else if (k == "delay") delay = std::atof(v.c_str());
    else if (k == "waves") waves = std::atof(v.c_str());
    else overrides.push_back(a);
  }
  const auto cfg = berth::mppi::loop::loadConfig(berth::mppi::defaultConfigFile(berth::mppi::Profile::kBerth), overrides);
  const berth::VesselState s0 = start == "behind" ? berth::VesselState{15.0, -5.0, M_PI, 0, 0, 0}
                                                  : berth::VesselState{5.0, -6.0, 0.3, 0, 0, 0};
  int docked = 0;
  for (int k = 1; k <= seeds; ++k) {
    auto re = presetRealism(preset, std::uint32_t(k));
    re.failed = fail;
    re.stuck = stuck;
    re.fail_time = fail_time;
    re.tell_controller = tell != 0;
    if (dock_sigma >= 0.0) re.dock_sigma_pos = dock_sigma;
    if (odom_sigma >= 0.0) re.sigma_pos = odom_sigma;
    if (gust >= 0.0) re.gust_sigma = gust;
    if (deadband >= 0.0) re.deadband = deadband;
    if (delay >= 0.0) re.odom_delay = re.command_latency = delay;
    if (waves >= 0.0) re.wave_amplitude = waves;
    const auto r = berth::mppi::loop::runRealism(cfg, s0, berth::mppi::loop::defaultDock(), seconds, re);
    docked += r.docked;
    std::printf("seed %d: %s%s t=%.1f err %.3f m %.2f deg speed %.4f\n", k, r.docked ? "docked" : "NOT docked",
                r.contact ? " CONTACT" : "", r.docked_time, r.pos_err, r.head_err_deg, r.speed);
  }
  std::printf("%d / %d docked\n", docked, seeds);
  return 0;
}
