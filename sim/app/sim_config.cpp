// The simulator component's parameters, step schedule and command line (sim_config.hpp).
#include "sim_config.hpp"

#include "berth/core/log.hpp"
#include "berth/sim/scenarios.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace berth::sim_app {

SimComponentConfig componentConfig(params::Parameters& p) {
  SimComponentConfig c;
  c.control_period = p.declareDouble("control.period", 0.1, 0.01, 1.0, "control step (s); the controller answers each");
  c.odom_rate_hz = p.declareDouble("odom.rate_hz", 50.0, 1.0, 1000.0, "odometry publication rate (Hz)");
  c.lockstep_timeout_s = p.declareDouble("lockstep.timeout_s", 2.0, 0.01, 600.0,
                                         "wall-clock wait for an answer before it counts as a missed deadline (s)");
  c.startup_timeout_s = p.declareDouble("lockstep.startup_timeout_s", 60.0, 0.1, 3600.0,
                                        "wall-clock wait for the controller (and perception) to appear (s)");
  c.require_perception = p.declareBool("lockstep.require_perception", true,
                                       "wait for a DockDetection answering each scan (false: controller only)");
  c.extra_readers = static_cast<int>(p.declareInt(
      "lockstep.extra_readers", 0, 0, 64,
      "further readers of /scan and /odom (e.g. berth_record) to wait for at start-up; with any, the reliable "
      "writers (/odom, /tf, /thruster_status) also keep every sample until acknowledged, so they miss none"));
  c.watchdog_s = p.declareDouble("realtime.watchdog_s", 0.5, 0.01, 10.0,
                                 "real-time mode: a command older than this (s) is dropped, thrust zero");
  c.linger_s = p.declareDouble("linger_s", 1.0, 0.0, 60.0, "keep the final /episode published this long (s)");
  c.scan_drop_rate = p.declareDouble("lidar.publish_drop_rate", 0.0, 0.0, 1.0,
                                     "fault injection: fraction of scans computed but not published (seeded); in "
                                     "lockstep the simulator does not wait for a detection of a scan it dropped");
  c.max_future_s = p.declareDouble("realtime.max_future_s", 1.0, 0.0, 3600.0,
                                   "commands (real time) and detections stamped this far after sim time are rejected (s)");
  c.diag_stale_s = p.declareDouble("diagnostics.stale_after_s", 1.0, 0.05, 600.0,
                                   "/diagnostics: a peer topic without a sample this long (wall s) is WARN");
  return c;
}

StepSchedule stepSchedule(const SimComponentConfig& cc, const sim::SimulatorConfig& sc) {
  StepSchedule s;
  s.steps_per_control = static_cast<int>(std::lround(cc.control_period / sc.physics_dt));
  s.steps_per_odom = std::max(1, static_cast<int>(std::lround(1.0 / (cc.odom_rate_hz * sc.physics_dt))));
  s.controls_per_scan = std::max(1, static_cast<int>(std::lround(1.0 / (sc.lidar.rate_hz * cc.control_period))));
  if (std::abs(s.steps_per_control * sc.physics_dt - cc.control_period) > 1e-9) {
    throw params::ParameterError("control.period " + formatFixed(cc.control_period, 4) +
                                 ": expected a multiple of physics.dt " + formatFixed(sc.physics_dt, 4));
  }
  return s;
}

void addSimOptions(cli::CommandLine& cl) {
  cl.addOption("--start", "X,Y,PSI_DEG", "start pose (m, m, degrees)");
  cl.addOption("--scenario", "NAME", "draw the start from a region of the scenarios file (front, side, behind...)");
  cl.addOption("--scenarios-file", "FILE", "scenario regions (default config/scenarios.yaml)");
  cl.addOption("--seed", "N", "seed of the start draw and of every noise source (default: parameter seed)");
  cl.addOption("--out", "DIR", "write trajectory.csv, result.json, timing.json here");
  cl.addOption("--episodes", "FILE",
               "run several lockstep episodes one after the other, a line `SCENARIO SEED OUT_DIR` each (instead "
               "of --start/--scenario, --seed, --out); the peers reset on each (sim time goes back to 0)");
  cl.addSwitch("--realtime", "sim time follows the wall clock (default: lockstep)");
  cl.addOption("--rate-factor", "F", "real-time mode: sim seconds per wall second (default 1)");
}

void applySeedOption(const cli::CommandLine& cl, params::Parameters& p) {
  if (auto seed = cl.integer("--seed", 0, 1L << 62)) p.setOverride("seed=" + std::to_string(*seed));
}

namespace {

std::string scenariosFile(const cli::CommandLine& cl) {
  return cl.value("--scenarios-file").value_or(std::string(BERTH_CONFIG_DIR) + "/scenarios.yaml");
}

Pose2 drawFrom(const std::vector<sim::ScenarioRegion>& regions, const std::string& name, std::uint64_t seed,
               const sim::SimulatorConfig& sc) {
  return sim::drawStart(sim::findScenario(regions, name), seed, sc.world, sc.footprint, 0.3);
}

Pose2 startPose(const cli::CommandLine& cl, const sim::SimulatorConfig& sc) {
  if (cl.has("--start") && cl.has("--scenario")) throw cli::UsageError("give --start or --scenario, not both");
  Pose2 start = EpisodeSpec{}.start;
  if (auto s = cl.numbers("--start", 3)) {
    start = {(*s)[0], (*s)[1], degToRad((*s)[2])};
  } else if (auto name = cl.value("--scenario")) {
    try {
      start = drawFrom(sim::loadScenarios(scenariosFile(cl)), *name, sc.seed, sc);
    } catch (const sim::ScenarioError& e) {
      throw cli::UsageError(std::string("--scenario ") + *name + ": " + e.what());
    }
  }
  return start;
}

}  // namespace

std::vector<EpisodeSpec> episodesFromFile(const std::string& path, const std::string& scenarios_file,
                                          const sim::SimulatorConfig& sc) {
  std::ifstream in(path);
  if (!in) throw cli::UsageError("--episodes " + path + ": cannot read the file");
  std::vector<sim::ScenarioRegion> regions;
  try {
    regions = sim::loadScenarios(scenarios_file);
  } catch (const sim::ScenarioError& e) {
    throw cli::UsageError("--episodes " + path + ": " + e.what());
  }
  std::vector<EpisodeSpec> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string scenario, seed_text, dir, extra;
    if (!(words >> scenario)) continue;  // blank
    const std::string where = "--episodes " + path + ":" + std::to_string(n) + ": ";
    if (!(words >> seed_text >> dir) || (words >> extra)) {
      throw cli::UsageError(where + "expected `SCENARIO SEED OUT_DIR` (three words), got '" + line + "'");
    }
    std::uint64_t seed = 0;
    const auto [end, ec] = std::from_chars(seed_text.data(), seed_text.data() + seed_text.size(), seed);
    if (ec != std::errc() || end != seed_text.data() + seed_text.size() || seed > (1ULL << 62)) {
      throw cli::UsageError(where + "seed '" + seed_text + "': expected an integer in [0, 2^62]");
    }
    EpisodeSpec e;
    e.seed = seed;
    e.out_dir = dir;
    e.label = scenario + " seed " + seed_text;
    try {
      e.start = drawFrom(regions, scenario, seed, sc);
    } catch (const sim::ScenarioError& err) {
      throw cli::UsageError(where + "scenario '" + scenario + "': " + err.what());
    }
    out.push_back(std::move(e));
  }
  if (out.empty()) throw cli::UsageError("--episodes " + path + ": no episode (expected `SCENARIO SEED OUT_DIR` lines)");
  return out;
}

SimLaunch launchFromCommandLine(const cli::CommandLine& cl, const sim::SimulatorConfig& sc) {
  SimLaunch launch;
  launch.rate_factor = cl.number("--rate-factor").value_or(1.0);
  if (!(launch.rate_factor > 0.0 && launch.rate_factor <= 100.0)) {
    throw cli::UsageError("--rate-factor: expected a number in (0, 100]");
  }
  launch.realtime = cl.has("--realtime");
  if (auto file = cl.value("--episodes")) {
    if (launch.realtime) throw cli::UsageError("--episodes runs lockstep episodes: drop --realtime");
    for (const char* other : {"--start", "--scenario", "--seed", "--out"}) {
      if (cl.has(other)) {
        throw cli::UsageError(std::string("--episodes: each episode's ") + (other + 2) +
                              " is in the file; drop " + other);
      }
    }
    launch.episodes = episodesFromFile(*file, scenariosFile(cl), sc);
    launch.batch = true;
    return launch;
  }
  EpisodeSpec one;
  one.start = startPose(cl, sc);
  one.seed = sc.seed;
  one.out_dir = cl.value("--out").value_or("");
  launch.episodes.push_back(std::move(one));
  return launch;
}

}  // namespace berth::sim_app
