// berth_sim as a process, driven over DDS by a constant-thrust controller process: the
// trajectory it writes equals the library's run of the same input, byte for byte.
#include "berth/core/parameters.hpp"
#include "berth/sim/simulator.hpp"
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <thread>

using namespace berth::testing;
using namespace std::chrono_literals;

namespace {
std::vector<std::string> simArgs(const DomainLease& d, const std::string& out, const std::string& max_time) {
  return {"berth_sim", "--domain", std::to_string(d.id()), "--start", "2,-6,10", "--out", out,
          "--param", "lockstep.require_perception=false", "--param", "episode.max_time=" + max_time,
          "--param", "linger_s=0", "--param", "lockstep.startup_timeout_s=20"};
}
}  // namespace

TEST(SimProcess, ConstantThrustTrajectoryMatchesLibraryRun) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("sim_constant_thrust"));
  const std::string out = procs.logDir() + "/run";
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", std::to_string(domain.id()),
                                             "--thrust", "4,3,1,-0.5"});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 10s)) << procs.log(ctl);
  const int sim = procs.start("sim", simArgs(domain, out, "6"));
  const auto code = procs.waitExit(sim, 60s);
  ASSERT_TRUE(code.has_value()) << procs.log(sim);
  ASSERT_EQ(*code, 0) << procs.log(sim);
  const std::string csv = readTextFile(out + "/trajectory.csv");
  const std::string result = readTextFile(out + "/result.json");
  EXPECT_NE(result.find("\"outcome\":\"timeout\""), std::string::npos) << result;
  EXPECT_NE(result.find("\"missed_deadlines\":0}"), std::string::npos) << result;

  // The same input through the library alone.
  berth::params::Parameters p("berth_sim");
  p.loadFile(std::string(BERTH_CONFIG_DIR) + "/berth_sim.yaml");
  p.setOverride("episode.max_time=6");
  berth::sim::Simulator lib(berth::sim::simulatorConfigFromParameters(p));
  lib.reset({2.0, -6.0, berth::degToRad(10.0)});
  std::string expected = berth::sim::Simulator::trajectoryCsvHeader();
  const berth::Thrusts cmd{4, 3, 1, -0.5};
  while (!lib.episode().finished()) {
    lib.appendTrajectoryCsvRow(expected);
    lib.recordControlStep(cmd);
    for (int i = 0; i < 10 && !lib.episode().finished(); ++i) lib.step(cmd);
  }
  lib.appendTrajectoryCsvRow(expected);
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 50);
  EXPECT_EQ(csv, expected);
  EXPECT_EQ(procs.log(sim).find("two writers"), std::string::npos) << procs.log(sim);  // one controller
}

// A second controller answering the same simulator (a stray process on the domain, a second
// launch) drives the vessel whenever its answer comes first: the simulator says so.
TEST(SimProcess, TwoControllersAnsweringAreWarnedAbout) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("sim_two_controllers"));
  const std::string out = procs.logDir() + "/run";
  for (const char* name : {"controller_a", "controller_b"}) {
    const int ctl = procs.start(name, {"berth_test_controller", "--domain", std::to_string(domain.id()), "--thrust",
                                       name[11] == 'a' ? "4,3,1,-0.5" : "1,1,1,1"});
    ASSERT_TRUE(procs.waitForLog(ctl, "ready", 10s)) << procs.log(ctl);
  }
  const int sim = procs.start("sim", simArgs(domain, out, "2"));
  ASSERT_EQ(procs.waitExit(sim, 60s).value_or(-1), 0) << procs.log(sim);
  const std::string log = procs.log(sim);
  EXPECT_NE(log.find("WARN: /cmd_thrust: commands from two writers within 1 s"), std::string::npos) << log;
  EXPECT_NE(log.find("two controllers on domain " + std::to_string(domain.id())), std::string::npos) << log;
  EXPECT_EQ(log.find("two writers", log.find("two writers") + 1), std::string::npos) << "warned more than once\n" << log;
}

TEST(SimProcess, MissingControllerCountsMissedDeadlinesAndZeroThrust) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("sim_missed"));
  const std::string out = procs.logDir() + "/run";
  // A controller that matches the topics but never answers: every step is a missed deadline.
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", std::to_string(domain.id()), "--mute"});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 10s));
  auto args = simArgs(domain, out, "0.5");
  args.insert(args.end(), {"--param", "lockstep.timeout_s=0.05"});
  const int sim = procs.start("sim", args);
  const auto code = procs.waitExit(sim, 60s);
  ASSERT_TRUE(code.has_value()) << procs.log(sim);
  EXPECT_EQ(*code, 0) << procs.log(sim);
  const std::string result = readTextFile(out + "/result.json");
  EXPECT_NE(result.find("\"missed_deadlines\":5}"), std::string::npos) << result;  // 0.5 s = 5 steps
  EXPECT_NE(procs.log(sim).find("missed deadline: no ThrustCommand for step 0"), std::string::npos) << procs.log(sim);
  // Zero thrust on every row (columns cmd0..cmd3).
  std::istringstream rows(readTextFile(out + "/trajectory.csv"));
  std::string row;
  std::getline(rows, row);  // header
  int n = 0;
  while (std::getline(rows, row)) {
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    ASSERT_GE(f.size(), 11u) << row;
    for (int j = 7; j <= 10; ++j) EXPECT_EQ(f[j], "0.0000") << row;
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(SimProcess, BadInputExitsTwoWithMessage) {
  ProcessGroup procs(testOutputDir("sim_bad_input"));
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {{"berth_sim", "--param", "vessel.m11=-1"}, "'vessel.m11' = -1: expected a number in"},
      {{"berth_sim", "--param", "bogus.key=1"}, "unknown parameter(s) for node 'berth_sim': bogus.key"},
      {{"berth_sim", "--start", "1,2"}, "--start '1,2': expected 3 comma-separated numbers"},
      {{"berth_sim", "--scenario", "nowhere"}, "unknown scenario 'nowhere'"},
      {{"berth_sim", "--frobnicate"}, "unknown argument '--frobnicate'"},
      {{"berth_sim", "--params-file", "/nonexistent.yaml"}, "/nonexistent.yaml: cannot open parameter file"},
      {{"berth_sim", "--domain", "900"}, "--domain '900': expected an integer in [0, 232]"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const int p = procs.start("case" + std::to_string(i), cases[i].args);
    EXPECT_EQ(procs.waitExit(p, 20s).value_or(-1), 2) << procs.log(p);
    EXPECT_NE(procs.log(p).find(cases[i].needle), std::string::npos) << procs.log(p);
  }
}

TEST(SimProcess, RealTimeModeFollowsTheWallClock) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("sim_realtime"));
  const std::string out = procs.logDir() + "/run";
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", std::to_string(domain.id()),
                                             "--thrust", "3,3,0,0"});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 10s));
  auto args = simArgs(domain, out, "4");
  args.insert(args.end(), {"--realtime", "--rate-factor", "4"});
  const int sim = procs.start("sim", args);
  ASSERT_EQ(procs.waitExit(sim, 60s).value_or(-1), 0) << procs.log(sim);
  const std::string timing = readTextFile(out + "/timing.json");
  EXPECT_NE(timing.find("\"mode\": \"realtime\""), std::string::npos) << timing;
  const auto pos = timing.find("\"sim_per_wall\": ");
  ASSERT_NE(pos, std::string::npos) << timing;
  const double ratio = std::stod(timing.substr(pos + 16));
  EXPECT_GT(ratio, 3.0) << timing;  // 4 s of sim time at 4x: about 1 s of wall time
  EXPECT_LT(ratio, 4.3) << timing;
  const std::string result = readTextFile(out + "/result.json");
  EXPECT_NE(result.find("\"path_length\":"), std::string::npos);
  EXPECT_EQ(result.find("\"path_length\":0.000000"), std::string::npos) << "the vessel did not move: " << result;
}

TEST(SimProcess, RealTimeWatchdogZeroesThrustWhenTheControllerDies) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("sim_watchdog"));
  const std::string out = procs.logDir() + "/run";
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", std::to_string(domain.id()),
                                             "--thrust", "3,3,0,0"});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 10s));
  auto args = simArgs(domain, out, "6");
  args.insert(args.end(), {"--realtime", "--rate-factor", "2"});
  const int sim = procs.start("sim", args);
  ASSERT_TRUE(procs.waitForLog(sim, "ready", 10s));
  std::this_thread::sleep_for(1200ms);
  procs.signal(ctl, SIGKILL);
  ASSERT_EQ(procs.waitExit(sim, 60s).value_or(-1), 0) << procs.log(sim);
  EXPECT_NE(procs.log(sim).find("watchdog: last ThrustCommand older than"), std::string::npos) << procs.log(sim);
  // The last rows of the trajectory have zero commanded thrust; earlier ones had 3 N.
  const std::string csv = readTextFile(out + "/trajectory.csv");
  EXPECT_NE(csv.find(",3.0000,3.0000,0.0000,0.0000,"), std::string::npos);
  const auto last_line = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  EXPECT_NE(last_line.find(",0.0000,0.0000,0.0000,0.0000,"), std::string::npos) << last_line;
}
