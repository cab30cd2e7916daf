// The emergency stop (/estop, std_msgs/Bool, berth/common/estop.hpp) over real Fast DDS:
//   - the subscription: a late joiner gets the latched state, a volatile writer is obeyed too,
//     a sample delivered through both readers counts once;
//   - a lockstep docking (sim + perception + mppi processes): /estop true at t ~ 5 s makes every
//     /cmd_thrust zero from the next control step on and the vessel's speed decays; /estop false
//     resumes control and the vessel docks;
//   - berth_sim alone, driven by a constant-thrust controller that ignores /estop: the relay
//     holds the thrust at zero and the vessel does not move (a positive control without the
//     stop accelerates).
#include "berth/common/dds.hpp"
#include "berth/common/estop.hpp"
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

using namespace berth::testing;
using namespace std::chrono_literals;
namespace bd = berth::dds;

namespace {

template <class Pred>
bool waitUntil(Pred done, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(1ms);
  }
  return done();
}

std_msgs::msg::Bool estopMsg(bool engaged) {
  std_msgs::msg::Bool b;
  b.data(engaged);
  return b;
}

/// The sim time in a component's log line "e-stop <what> at t = X s", NaN if absent.
double loggedTime(const std::string& log, const std::string& what) {
  std::smatch m;
  if (!std::regex_search(log, m, std::regex("e-stop " + what + " at t = (-?[0-9.]+) s"))) return std::nan("");
  return std::stod(m[1]);
}

double jsonNumber(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\":\\s*(-?[0-9.eE+-]+)"))) return std::nan("");
  return std::stod(m[1]);
}

/// What a test participant sees of a run: sim time, every command, every odometry speed.
class Watch {
 public:
  struct Cmd {
    double stamp;
    std::array<double, 4> thrust;
  };
  explicit Watch(bd::Participant& p) {
    clock_ = p.subscribe<rosgraph_msgs::msg::Clock>(
        "/clock", bd::QosProfile::kClock,
        [this](const rosgraph_msgs::msg::Clock& c, const auto&) { t_.store(bd::fromTimeMsg(c.clock())); });
    cmd_ = p.subscribe<berth_msgs::msg::ThrustCommand>(
        "/cmd_thrust", bd::QosProfile::kDefault, [this](const berth_msgs::msg::ThrustCommand& c, const auto&) {
          std::lock_guard<std::mutex> l(m_);
          cmds_.push_back({bd::fromTimeMsg(c.header().stamp()), c.thrust()});
        });
    odom_ = p.subscribe<nav_msgs::msg::Odometry>(
        "/odom", bd::QosProfile::kDefault, [this](const nav_msgs::msg::Odometry& o, const auto&) {
          std::lock_guard<std::mutex> l(m_);
          speeds_.emplace_back(bd::fromTimeMsg(o.header().stamp()),
                               std::hypot(o.twist().twist().linear().x(), o.twist().twist().linear().y()));
        });
  }
  double simTime() const { return t_.load(); }
  std::vector<Cmd> commands() {
    std::lock_guard<std::mutex> l(m_);
    return cmds_;
  }
  /// The speed of the last odometry stamped at or before t (NaN: none).
  double speedAt(double t) {
    std::lock_guard<std::mutex> l(m_);
    double v = std::nan("");
    for (const auto& [s, speed] : speeds_) {
      if (s <= t + 1e-9) v = speed;
    }
    return v;
  }

 private:
  std::atomic<double> t_{-1.0};
  std::mutex m_;
  std::vector<Cmd> cmds_;
  std::vector<std::pair<double, double>> speeds_;
  std::unique_ptr<bd::Subscription<rosgraph_msgs::msg::Clock>> clock_;
  std::unique_ptr<bd::Subscription<berth_msgs::msg::ThrustCommand>> cmd_;
  std::unique_ptr<bd::Subscription<nav_msgs::msg::Odometry>> odom_;
};

bool allZero(const std::array<double, 4>& f) {
  for (double x : f) {
    if (x != 0.0) return false;
  }
  return true;
}

}  // namespace

TEST(Estop, LateJoinerGetsTheLatchedStateAndAVolatileWriterIsObeyedToo) {
  DomainLease domain;
  bd::Participant operator_part(domain.id(), "berth_test");
  auto latched = operator_part.publisher<std_msgs::msg::Bool>(bd::kEstopTopic, bd::QosProfile::kLatched);
  ASSERT_TRUE(latched->publish(estopMsg(true)));  // before any component exists

  bd::Participant component(domain.id(), "berth_estop_test_component");
  std::mutex m;
  std::vector<bool> changes;
  bd::EstopSubscription estop(component, [&](bool engaged) {
    std::lock_guard<std::mutex> l(m);
    changes.push_back(engaged);
  });
  ASSERT_TRUE(waitUntil([&] { return estop.engaged(); }, 10s)) << "the latched true never reached the late joiner";
  // The latched writer matches both readers; only the transient-local one gets the history.
  ASSERT_TRUE(waitUntil([&] { return latched->matched() >= 2; }, 10s)) << latched->matched();
  EXPECT_EQ(estop.engagements(), 1u);

  ASSERT_TRUE(latched->publish(estopMsg(false)));
  ASSERT_TRUE(waitUntil([&] { return !estop.engaged(); }, 10s));
  ASSERT_TRUE(latched->publish(estopMsg(false)));  // a repeated state is no change
  std::this_thread::sleep_for(300ms);              // time for the second reader's copies
  EXPECT_EQ(estop.samples(), 3u) << "each sample arrives through both readers and must count once";

  // A publisher with a node's default QoS (volatile): the latched reader cannot match it (it
  // requests more durability than offered); the other does.
  auto plain = operator_part.publisher<std_msgs::msg::Bool>(bd::kEstopTopic, bd::QosProfile::kDefault);
  ASSERT_TRUE(waitUntil([&] { return plain->matched() >= 1; }, 10s));
  ASSERT_TRUE(plain->publish(estopMsg(true)));
  ASSERT_TRUE(waitUntil([&] { return estop.engaged(); }, 10s)) << "a volatile writer's stop was ignored";
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(estop.engagements(), 2u);
  std::lock_guard<std::mutex> l(m);
  EXPECT_EQ(changes, (std::vector<bool>{true, false, true}));
}

TEST(Estop, LockstepDockingStopsAtOnceAndResumesWhenReleased) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir("estop_docking"));
  const std::string out = procs.logDir() + "/run";
  bd::Participant test(domain.id(), "berth_test");
  Watch watch(test);
  auto estop = test.publisher<std_msgs::msg::Bool>(bd::kEstopTopic, bd::QosProfile::kLatched);

  const int perc = procs.start("perception", {"berth_perception", "--domain", d, "--out", out});
  const int mppi = procs.start("mppi", {"berth_mppi", "--domain", d});
  for (int i : {perc, mppi}) ASSERT_TRUE(procs.waitForLog(i, "ready", 30s)) << procs.log(i);
  const int sim = procs.start("sim", {"berth_sim", "--domain", d, "--out", out, "--scenario", "front", "--seed", "11",
                                      "--param", "linger_s=0"});
  // Both readers of berth_mppi and of berth_sim matched: the stop reaches them without discovery delay.
  ASSERT_TRUE(waitUntil([&] { return estop->matched() >= 4; }, 30s)) << estop->matched() << "\n" << procs.log(sim);

  ASSERT_TRUE(waitUntil([&] { return watch.simTime() >= 5.0; }, 120s)) << procs.log(sim);
  const double t_before = watch.simTime();
  ASSERT_TRUE(estop->publish(estopMsg(true)));
  const double t_after = watch.simTime();
  ASSERT_TRUE(waitUntil([&] { return watch.simTime() >= t_after + 8.0; }, 120s)) << procs.log(sim);
  const double t_release_before = watch.simTime();
  ASSERT_TRUE(estop->publish(estopMsg(false)));

  const int rc = procs.waitExit(sim, 300s).value_or(-1);
  std::this_thread::sleep_for(200ms);
  procs.stopAll();
  const std::string sim_log = procs.log(sim), mppi_log = procs.log(mppi);
  const std::string why = "\n--- sim ---\n" + sim_log.substr(sim_log.size() > 3000 ? sim_log.size() - 3000 : 0) +
                          "\n--- mppi ---\n" + mppi_log.substr(mppi_log.size() > 3000 ? mppi_log.size() - 3000 : 0);
  ASSERT_EQ(rc, 0) << why;

  // Both components engaged once, not before the publish and soon after it (lockstep runs about
  // ten times faster than real time: 1 s of sim time is ~0.1 s of wall time for the sample).
  const double mppi_on = loggedTime(mppi_log, "engaged"), mppi_off = loggedTime(mppi_log, "released");
  const double sim_on = loggedTime(sim_log, "engaged"), sim_off = loggedTime(sim_log, "released");
  for (double on : {mppi_on, sim_on}) {
    ASSERT_FALSE(std::isnan(on)) << "no 'e-stop engaged' line" << why;
    EXPECT_GE(on, t_before - 1e-9) << why;
    EXPECT_LE(on, t_after + 1.0) << why;
  }
  for (double off : {mppi_off, sim_off}) {
    ASSERT_FALSE(std::isnan(off)) << "no 'e-stop released' line" << why;
    EXPECT_GE(off, t_release_before - 1e-9) << why;
  }
  EXPECT_NEAR(mppi_on, sim_on, 0.1 + 1e-9) << "one control step apart at most";

  // Every command from one control step after the first component engaged until the release is
  // zero; before the stop and after the release the controller does drive the vessel.
  const double on = std::min(mppi_on, sim_on) + 0.1 + 1e-9;
  const double off = std::min(mppi_off, sim_off);
  int stopped = 0, driving_before = 0, driving_after = 0;
  for (const auto& c : watch.commands()) {
    if (c.stamp >= on && c.stamp < off - 1e-9) {
      ++stopped;
      EXPECT_TRUE(allZero(c.thrust)) << "t = " << c.stamp << ": " << c.thrust[0] << ", " << c.thrust[1] << ", "
                                     << c.thrust[2] << ", " << c.thrust[3];
    } else if (c.stamp < t_before && !allZero(c.thrust)) {
      ++driving_before;
    } else if (c.stamp > std::max(mppi_off, sim_off) && !allZero(c.thrust)) {
      ++driving_after;
    }
  }
  EXPECT_GE(stopped, 70) << "8 s of stop at 10 Hz";
  EXPECT_GT(driving_before, 10);
  EXPECT_GT(driving_after, 10) << "control did not resume" << why;

  // The vessel coasts down: damping only (surge time constant m11/d11 = 2 s).
  const double v_on = watch.speedAt(sim_on), v_later = watch.speedAt(sim_on + 6.0);
  ASSERT_GT(v_on, 0.1) << "the vessel must be moving when stopped for this check to bite";
  EXPECT_LT(v_later, 0.3 * v_on) << "speed " << v_on << " -> " << v_later;

  // The simulator's own record (a row holds the command of the period that ended at its time):
  // zero commanded thrust while stopped, the engaged time, the outcome.
  for (const auto& r : csvRows(readTextFile(out + "/trajectory.csv"))) {
    ASSERT_GE(r.size(), 11u);
    if (r[0] > sim_on + 1e-9 && r[0] <= sim_off + 1e-9) {
      for (int j = 7; j <= 10; ++j) EXPECT_EQ(r[j], 0.0) << "t = " << r[0];
    }
  }
  const std::string result = readTextFile(out + "/result.json");
  EXPECT_NEAR(jsonNumber(result, "estop_time"), sim_off - sim_on, 0.05) << result;
  EXPECT_GT(jsonNumber(result, "estop_time"), 7.0) << result;
  EXPECT_EQ(jsonNumber(result, "missed_deadlines"), 0.0) << result;
  EXPECT_NE(result.find("\"outcome\":\"docked\""), std::string::npos) << result << why;
}

namespace {
/// berth_sim alone for 3 s of sim time, driven by berth_test_controller at 4 N surge on both
/// surge thrusters; `estop` engaged (latched) before the simulator starts. Returns the final
/// row of trajectory.csv; the logs and result.json in `log`, `result`.
std::vector<std::vector<double>> constantThrustRun(const std::string& name, bool estop, std::string& log,
                                                   std::string& result) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir(name));
  const std::string out = procs.logDir() + "/run";
  bd::Participant test(domain.id(), "berth_test");
  auto pub = test.publisher<std_msgs::msg::Bool>(bd::kEstopTopic, bd::QosProfile::kLatched);
  if (estop) pub->publish(estopMsg(true));
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", d, "--thrust", "4,4,0,0"});
  EXPECT_TRUE(procs.waitForLog(ctl, "ready", 20s)) << procs.log(ctl);
  const int sim = procs.start("sim", {"berth_sim", "--domain", d, "--start", "2,-6,0", "--out", out, "--param",
                                      "lockstep.require_perception=false", "--param", "episode.max_time=3", "--param",
                                      "linger_s=0", "--param", "lockstep.startup_timeout_s=20"});
  const int rc = procs.waitExit(sim, 60s).value_or(-1);
  log = procs.log(sim);
  EXPECT_EQ(rc, 0) << log;
  result = readTextFile(out + "/result.json");
  return csvRows(readTextFile(out + "/trajectory.csv"));
}
}  // namespace

TEST(Estop, SimulatorRelayHoldsARogueControllerAtZeroThrust) {
  std::string log, result;
  const auto rows = constantThrustRun("estop_relay", true, log, result);
  ASSERT_GT(rows.size(), 25u) << log;
  // The stop was there before the simulator joined: engaged at the first step (latched sample).
  EXPECT_EQ(loggedTime(log, "engaged"), 0.0) << log;
  for (const auto& r : rows) {
    ASSERT_GE(r.size(), 15u);
    for (int j = 7; j <= 14; ++j) EXPECT_EQ(r[j], 0.0) << "t = " << r[0] << " column " << j;  // commanded, actual
    EXPECT_EQ(std::hypot(r[4], r[5]), 0.0) << "t = " << r[0];
  }
  EXPECT_NEAR(jsonNumber(result, "estop_time"), 3.0, 0.11) << result;
  EXPECT_EQ(jsonNumber(result, "missed_deadlines"), 0.0) << result;

  // Positive control: the same controller without the stop accelerates the vessel.
  std::string log2, result2;
  const auto free_rows = constantThrustRun("estop_relay_control", false, log2, result2);
  ASSERT_FALSE(free_rows.empty()) << log2;
  EXPECT_GT(free_rows.back()[4], 0.3) << "8 N of surge for 3 s";
  EXPECT_TRUE(std::isnan(loggedTime(log2, "engaged"))) << log2;
  EXPECT_EQ(jsonNumber(result2, "estop_time"), 0.0) << result2;
}

TEST(Estop, RealTimeSimulatorCutsTheThrustWithinAControlStep) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir("estop_realtime"));
  const std::string out = procs.logDir() + "/run";
  bd::Participant test(domain.id(), "berth_test");
  Watch watch(test);
  auto estop = test.publisher<std_msgs::msg::Bool>(bd::kEstopTopic, bd::QosProfile::kLatched);
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", d, "--thrust", "4,4,0,0"});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 20s)) << procs.log(ctl);
  const int sim = procs.start("sim", {"berth_sim", "--domain", d, "--start", "2,-6,0", "--out", out, "--realtime",
                                      "--rate-factor", "2", "--param", "lockstep.require_perception=false",
                                      "--param", "episode.max_time=6", "--param", "linger_s=0"});
  ASSERT_TRUE(waitUntil([&] { return estop->matched() >= 2; }, 30s)) << procs.log(sim);
  ASSERT_TRUE(waitUntil([&] { return watch.simTime() >= 2.0; }, 60s)) << procs.log(sim);
  const double t_before = watch.simTime();
  ASSERT_TRUE(estop->publish(estopMsg(true)));
  const int rc = procs.waitExit(sim, 60s).value_or(-1);
  const std::string log = procs.log(sim);
  ASSERT_EQ(rc, 0) << log;
  const double on = loggedTime(log, "engaged");
  ASSERT_FALSE(std::isnan(on)) << log;
  EXPECT_GE(on, t_before - 0.02) << log;
  EXPECT_LE(on, t_before + 0.1) << "real time at 2x: the sample takes milliseconds, one control step at most\n" << log;
  double v_on = std::nan(""), v_end = 0.0;
  for (const auto& r : csvRows(readTextFile(out + "/trajectory.csv"))) {
    ASSERT_GE(r.size(), 11u);
    if (r[0] < on - 1e-9) continue;
    if (std::isnan(v_on)) v_on = r[4];
    v_end = r[4];
    if (r[0] > on + 0.1 + 1e-9) {
      for (int j = 7; j <= 10; ++j) EXPECT_EQ(r[j], 0.0) << "t = " << r[0];
    }
  }
  ASSERT_GT(v_on, 0.3) << "8 N of surge for 2 s";
  EXPECT_LT(v_end, 0.5 * v_on) << "the vessel coasts down: " << v_on << " -> " << v_end;
  EXPECT_NEAR(jsonNumber(readTextFile(out + "/result.json"), "estop_time"), 6.0 - on, 0.15);
}
