// Faults injected into the running three-process system in real-time mode (and lockstep where
// stated): a killed controller, perception or simulator, lost scans, late commands, and the
// silent-peer diagnostics. Each test asserts the outcome and what the components logged.
#include "reliability_harness.hpp"

#include <signal.h>

using namespace berth::testing;

namespace {
constexpr const char* kRate = "3";  // sim seconds per wall second

namespace C = berth_msgs::msg::ThrustCommand_Constants;

}  // namespace

// 1. kill -9 the controller during the approach: the watchdog zeroes thrust within
//    realtime.watchdog_s, nothing collides; a restarted controller picks up and docks.
TEST(Faults, KilledControllerWatchdogThenRestartDocks) {
  RtRun run("rel_kill_controller");
  auto& [domain, procs, out, obs, s] = run;
  ASSERT_TRUE(run.start(kRate, {"--scenario", "front", "--seed", "11"}));
  ASSERT_TRUE(obs.waitSimTime(5.0, 30s)) << run.logs();
  const double t_kill = obs.simTime();
  procs.signal(s.mppi, SIGKILL);
  ASSERT_TRUE(procs.waitExit(s.mppi, 5s).has_value());
  ASSERT_TRUE(procs.waitForLog(s.sim, "watchdog: last ThrustCommand older than", 5s)) << run.logs();
  ASSERT_TRUE(obs.waitSimTime(t_kill + 4.0, 10s));
  const double t_restart = obs.simTime();
  const int mppi2 = procs.start("mppi2", mppiArgs(domain.id()));
  const auto code = procs.waitExit(s.sim, 200s);
  ASSERT_TRUE(code.has_value()) << run.logs();
  EXPECT_EQ(*code, 0);
  const std::string result = readTextFile(out + "/result.json");
  EXPECT_NE(result.find("\"outcome\":\"docked\""), std::string::npos) << result << run.logs();
  EXPECT_NE(procs.log(mppi2).find("ready"), std::string::npos);
  // The watchdog's log line names the sim time it fired at: within watchdog_s (+ one report
  // step) of the kill.
  const std::string sim_log = procs.log(s.sim);
  std::smatch m;
  std::regex_search(sim_log, m, std::regex("watchdog: last ThrustCommand older than [0-9.]+ s at t = ([0-9.]+) s"));
  ASSERT_FALSE(m.empty());
  const double t_watchdog = std::stod(m[1]);
  EXPECT_GE(t_watchdog, t_kill - 0.2);
  EXPECT_LE(t_watchdog, t_kill + 0.5 + 0.2) << "watchdog fired late";
  // Every trajectory row from the watchdog until the restart has zero commanded thrust.
  int zero_rows = 0;
  for (const auto& r : csvRows(readTextFile(out + "/trajectory.csv"))) {
    ASSERT_GE(r.size(), 11u);
    if (r[0] > t_watchdog + 0.05 && r[0] < t_restart) {
      ++zero_rows;
      for (int i = 7; i < 11; ++i) EXPECT_EQ(r[static_cast<std::size_t>(i)], 0.0) << "t = " << r[0];
    }
  }
  EXPECT_GT(zero_rows, 20);
}

// 2. Kill the perception: the controller keeps docking on the tracked estimate while it is
//    fresh (its age grows with sim time although no detection arrives), then holds position;
//    a restarted perception restores docking. supervisor.max_estimate_age is 6 s here instead
//    of the berth profile's 30 s to keep the test short (same code path).
TEST(Faults, KilledPerceptionEstimateAgesThenHoldsThenRestartDocks) {
  RtRun run("rel_kill_perception");
  auto& [domain, procs, out, obs, s] = run;
  constexpr double kMaxAge = 6.0;
  ASSERT_TRUE(run.start(kRate, {"--scenario", "front", "--seed", "11"}, {"--param", "supervisor.max_estimate_age=6"}));
  ASSERT_TRUE(obs.waitSimTime(3.0, 30s)) << run.logs();
  // The pipeline must be live before the kill: under load the controller's first odometry can
  // come seconds after the simulator started (discovery), and then the estimate it holds is
  // already old. Wait for 10 cycles in docking mode.
  const auto docking_cycles = [&] {
    int n = 0;
    for (const auto& [t, mode] : obs.modes()) n += mode == C::MODE_DOCKING;
    return n;
  };
  for (int i = 0; i < 300 && docking_cycles() < 10; ++i) std::this_thread::sleep_for(100ms);
  ASSERT_GE(docking_cycles(), 10) << "the controller never docked before the kill" << run.logs();
  procs.signal(s.perception, SIGKILL);
  std::this_thread::sleep_for(500ms);  // what the perception sent before it died has arrived
  // The estimate ages from the last scan that measured the dock (the observer's /clock lags the
  // simulator under load, so the kill's sim time is taken from the perception's last detection).
  const double t_kill = obs.lastMeasuredDetection();
  ASSERT_GT(t_kill, 0.0) << "no detection before the kill" << run.logs();
  ASSERT_TRUE(procs.waitForLog(s.mppi, "dock estimate stale", 30s)) << run.logs();
  std::smatch m;
  const std::string mlog = procs.log(s.mppi);
  ASSERT_TRUE(std::regex_search(mlog, m, std::regex("dock estimate stale at t = ([0-9.]+) s")));
  const double t_stale = std::stod(m[1]);
  EXPECT_GE(t_stale, t_kill + kMaxAge - 1.0) << "went stale too early";
  EXPECT_LE(t_stale, t_kill + kMaxAge + 1.0) << "went stale too late: the estimate did not age";
  ASSERT_TRUE(obs.waitSimTime(t_stale + 3.0, 10s));
  const double t_restart = obs.simTime();
  const int perc2 = procs.start("perception2", perceptionArgs(domain.id(), out + "2"));
  const auto code = procs.waitExit(s.sim, 200s);
  ASSERT_TRUE(code.has_value()) << run.logs();
  const std::string result = readTextFile(out + "/result.json");
  EXPECT_NE(result.find("\"outcome\":\"docked\""), std::string::npos) << result << run.logs();
  EXPECT_NE(procs.log(s.mppi).find("dock estimate fresh again"), std::string::npos) << run.logs();
  EXPECT_NE(procs.log(perc2).find("ready"), std::string::npos);
  // Modes: docking while the estimate is fresh, hold/search while stale, docking after restart.
  int docking_fresh = 0, other_fresh = 0, holding = 0, docking_stale = 0;
  for (const auto& [t, mode] : obs.modes()) {
    if (t > t_kill + 0.5 && t < t_kill + kMaxAge - 1.0) (mode == C::MODE_DOCKING ? docking_fresh : other_fresh)++;
    if (t > t_stale + 0.3 && t < t_restart) (mode == C::MODE_DOCKING ? docking_stale : holding)++;
  }
  EXPECT_GT(docking_fresh, 10);
  EXPECT_EQ(other_fresh, 0);
  EXPECT_GT(holding, 10);
  EXPECT_EQ(docking_stale, 0);
}

// 3. Kill and restart the simulator: perception and controller keep running, notice that sim
//    time went back, reset, and serve the new episode to a dock.
TEST(Faults, RestartedSimulatorIsServedWithoutRestartingTheOthers) {
  RtRun run("rel_restart_sim");
  auto& [domain, procs, out, obs, s] = run;
  ASSERT_TRUE(run.start(kRate, {"--scenario", "front", "--seed", "11"}, {}, out + "1"));
  ASSERT_TRUE(obs.waitSimTime(8.0, 30s)) << run.logs();
  procs.signal(s.sim, SIGKILL);
  ASSERT_TRUE(procs.waitExit(s.sim, 5s).has_value());
  std::this_thread::sleep_for(2s);
  s.sim = procs.start("sim2", rtSimArgs(domain.id(), out, kRate, {"--scenario", "side", "--seed", "12"}));
  const auto code = procs.waitExit(s.sim, 200s);
  ASSERT_TRUE(code.has_value()) << run.logs();
  EXPECT_EQ(*code, 0);
  const std::string result = readTextFile(out + "/result.json");
  EXPECT_NE(result.find("\"outcome\":\"docked\""), std::string::npos) << result << run.logs();
  EXPECT_TRUE(procs.running(s.perception));
  EXPECT_TRUE(procs.running(s.mppi));
  EXPECT_NE(procs.log(s.perception).find("new episode, tracker reset"), std::string::npos) << run.logs();
  EXPECT_NE(procs.log(s.mppi).find("new episode, controller reset"), std::string::npos) << run.logs();
}

// 4a. 20 % of the scans lost (lidar.publish_drop_rate, seeded) in real time: still docks; the
//     drops and missed deadlines are counted and reported.
TEST(Faults, RealTimeDocksWithTwentyPercentScanLoss) {
  RtRun run("rel_scan_loss_rt");
  auto& [domain, procs, out, obs, s] = run;
  ASSERT_TRUE(run.start(kRate, {"--scenario", "front", "--seed", "11", "--param", "lidar.publish_drop_rate=0.2"}));
  const auto code = procs.waitExit(s.sim, 200s);
  ASSERT_TRUE(code.has_value()) << run.logs();
  const std::string result = readTextFile(out + "/result.json");
  const std::string timing = readTextFile(out + "/timing.json");
  EXPECT_NE(result.find("\"outcome\":\"docked\""), std::string::npos) << result << run.logs();
  const double dropped = jsonNumber(timing, "dropped_scans");
  const double sim_time = jsonNumber(timing, "sim_time_s");
  EXPECT_GT(dropped, 0.1 * sim_time * 5.0) << timing;  // about 20 % of 5 Hz
  EXPECT_LT(dropped, 0.3 * sim_time * 5.0) << timing;
  EXPECT_FALSE(std::isnan(jsonNumber(result, "missed_deadlines"))) << result;
  EXPECT_FALSE(std::isnan(jsonNumber(timing, "late_commands"))) << timing;
  EXPECT_NE(procs.log(s.sim).find("dropped scans"), std::string::npos);
}

// 4b. Lockstep with 20 % scan loss: the simulator does not wait for the detection of a scan it
//     did not publish; the controller waits sync.detection_wait_s (set below lockstep.timeout_s)
//     and uses the previous detection. Docks with no missed deadline, and deterministically
//     (the same seed drops the same scans).
TEST(Faults, LockstepDocksWithTwentyPercentScanLossAndNoMissedDeadline) {
  DockingOptions o;
  o.sim_args = {"--scenario", "front", "--seed", "11", "--param", "lidar.publish_drop_rate=0.2"};
  o.mppi_args = {"--param", "sync.detection_wait_s=0.2"};
  const DockingRun r = runDocking("rel_scan_loss_lockstep", o);
  ASSERT_EQ(r.sim_exit, 0) << tail(r.sim_log);
  EXPECT_EQ(r.str("outcome"), "docked") << r.result_json << tail(r.sim_log) << tail(r.mppi_log);
  EXPECT_EQ(r.num("missed_deadlines"), 0.0) << r.result_json;
  const std::string timing = readTextFile(r.out_dir + "/timing.json");
  EXPECT_GT(jsonNumber(timing, "dropped_scans"), 5.0) << timing;
  EXPECT_NE(r.mppi_log.find("no DockDetection for the scan"), std::string::npos);
}

// 4c. Late commands in real time: a controller answering 2 s-old odometry. Every such command is
//     dropped (thrust zero), counted as a missed deadline and a late command, and logged.
TEST(Faults, LateCommandsAreDroppedCountedAndReported) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("rel_late_commands"));
  const std::string out = procs.logDir() + "/run";
  Observer obs(domain.id());
  namespace bd = berth::dds;
  auto pub = obs.participant().publisher<berth_msgs::msg::ThrustCommand>("/cmd_thrust", bd::QosProfile::kDefault);
  const int sim = procs.start("sim", rtSimArgs(domain.id(), out, kRate,
                                               {"--start", "2,-6,0", "--param", "lockstep.require_perception=false",
                                                "--param", "episode.max_time=8"}));
  std::atomic<bool> stop{false};
  std::thread feeder([&] {
    while (!stop.load()) {
      const double t = obs.simTime();
      if (t >= 0) {
        berth_msgs::msg::ThrustCommand c;
        c.header().stamp(bd::toTimeMsg(std::max(0.0, t - 2.0)));
        c.step(static_cast<std::uint64_t>(std::llround(std::max(0.0, t - 2.0) / 0.1)));
        c.thrust({3.0, 3.0, 0.0, 0.0});
        pub->publish(c);
      }
      std::this_thread::sleep_for(20ms);
    }
  });
  const auto code = procs.waitExit(sim, 60s);
  stop.store(true);
  feeder.join();
  ASSERT_TRUE(code.has_value()) << procs.log(sim);
  const std::string result = readTextFile(out + "/result.json");
  const std::string timing = readTextFile(out + "/timing.json");
  EXPECT_NE(procs.log(sim).find("late ThrustCommand"), std::string::npos) << procs.log(sim);
  EXPECT_GT(jsonNumber(timing, "late_commands"), 10.0) << timing;
  EXPECT_GT(jsonNumber(result, "missed_deadlines"), 10.0) << result;
  // Dropped: the commanded thrust stays zero from the moment commands are 2 s late.
  for (const auto& r : csvRows(readTextFile(out + "/trajectory.csv"))) {
    if (r[0] > 2.5) {
      EXPECT_EQ(r[7], 0.0) << "t = " << r[0];
    }
  }
}

// 5. Silent peers: DDS liveliness (every component writer offers a 1.5 s lease) and, in real
//    time, deadlines; each component reports its peers on /diagnostics at 1 Hz.
TEST(Faults, DiagnosticsReportSilentPeers) {
  RtRun run("rel_diagnostics");
  auto& [domain, procs, out, obs, s] = run;
  ASSERT_TRUE(run.start("1", {"--scenario", "front", "--seed", "11", "--param", "episode.max_time=60"}));
  constexpr int kOk = 0, kStale = 3;
  for (const char* name : {"berth_sim: /cmd_thrust", "berth_sim: /dock/detection", "berth_mppi: /odom",
                           "berth_mppi: /dock/detection", "berth_perception: /scan", "berth_perception: /odom"}) {
    EXPECT_TRUE(obs.waitStatus(name, kOk, 15s)) << name << ": " << obs.status(name).message << run.logs();
  }
  const auto ep = obs.status("berth_sim: episode");
  EXPECT_EQ(ep.values.count("missed_deadlines"), 1u) << ep.message;
  EXPECT_EQ(ep.values.count("dropped_scans"), 1u);
  // The perception dies: both of its readers report it STALE (writer liveliness lost or no
  // sample for diagnostics.stale_after_s), well before the participant lease drops the match.
  procs.signal(s.perception, SIGKILL);
  EXPECT_TRUE(obs.waitStatus("berth_mppi: /dock/detection", kStale, 6s))
      << obs.status("berth_mppi: /dock/detection").message;
  EXPECT_TRUE(obs.waitStatus("berth_sim: /dock/detection", kStale, 6s))
      << obs.status("berth_sim: /dock/detection").message;
  EXPECT_EQ(obs.status("berth_sim: /cmd_thrust").level, kOk);
  EXPECT_TRUE(procs.waitForLog(s.mppi, "diagnostics: /dock/detection STALE", 5s)) << run.logs();
  // The controller dies: the simulator's /cmd_thrust goes STALE (and the watchdog fires).
  procs.signal(s.mppi, SIGKILL);
  EXPECT_TRUE(obs.waitStatus("berth_sim: /cmd_thrust", kStale, 6s)) << obs.status("berth_sim: /cmd_thrust").message;
  EXPECT_TRUE(procs.waitForLog(s.sim, "diagnostics: /cmd_thrust STALE", 5s)) << run.logs();
  std::this_thread::sleep_for(1500ms);
  const auto ep2 = obs.status("berth_sim: episode");
  EXPECT_GT(std::stoi(ep2.values.count("missed_deadlines") ? ep2.values.at("missed_deadlines") : "0"), 0);
  EXPECT_EQ(ep2.level, 1) << ep2.message;
}

// 5b. Lockstep: no deadline is configured, so a slow lockstep run shows no deadline misses
//     and every peer OK.
TEST(Faults, LockstepDiagnosticsHaveNoSpuriousDeadlineMisses) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("rel_diagnostics_lockstep"));
  const std::string out = procs.logDir() + "/run";
  Observer obs(domain.id());
  const std::string d = std::to_string(domain.id());
  const int perc = procs.start("perception", {"berth_perception", "--domain", d});
  const int mppi = procs.start("mppi", {"berth_mppi", "--domain", d});
  const int sim = procs.start("sim", {"berth_sim", "--domain", d, "--out", out, "--scenario", "front", "--param",
                                      "episode.max_time=40", "--param", "linger_s=0"});
  ASSERT_TRUE(procs.waitForLog(sim, "ready", 20s));
  ASSERT_TRUE(obs.waitStatus("berth_mppi: /odom", 0, 20s)) << tail(procs.log(mppi));
  // 40 s of sim time: ~3 s normally, 85-100 s under ASan, over 120 s under ASan next to the other
  // docking tests (seen twice); the limit is sized for that, like the docking tests' limits.
  ASSERT_TRUE(procs.waitExit(sim, 240s).has_value());  // inside the ctest TIMEOUT of 300 s
  for (const char* name : {"berth_mppi: /odom", "berth_mppi: /dock/detection", "berth_perception: /scan"}) {
    const auto st = obs.status(name);
    EXPECT_EQ(st.values.count("deadline_misses") ? st.values.at("deadline_misses") : "?", "0") << name;
  }
  EXPECT_EQ(procs.log(perc).find("deadline missed"), std::string::npos);
  EXPECT_EQ(procs.log(mppi).find("deadline missed"), std::string::npos);
}
