// Bad samples from a foreign DDS writer injected into the running real-time system: NaN/Inf
// and huge thrusts, future-stamped commands, scans of the wrong length, all-NaN scans,
// future-stamped scans, detections with NaN poses or stamped in the future, NaN odometry.
// Every component keeps running, logs a (rate-limited) warning, and the simulator's trajectory
// has no NaN and stays physical (huge thrusts are saturated).
#include "reliability_harness.hpp"

#include <limits>

using namespace berth::testing;
namespace bd = berth::dds;

TEST(BadSamples, ComponentsRejectOrClampAndKeepRunning) {
  RtRun run("rel_bad_samples");
  auto& [domain, procs, out, obs, s] = run;
  auto& part = obs.participant();
  auto cmd_pub = part.publisher<berth_msgs::msg::ThrustCommand>("/cmd_thrust", bd::QosProfile::kDefault);
  auto scan_pub = part.publisher<sensor_msgs::msg::LaserScan>("/scan", bd::QosProfile::kSensorData);
  auto det_pub = part.publisher<berth_msgs::msg::DockDetection>("/dock/detection", bd::QosProfile::kDefault);
  auto odom_pub = part.publisher<nav_msgs::msg::Odometry>("/odom", bd::QosProfile::kDefault);
  ASSERT_TRUE(run.start("2", {"--scenario", "front", "--seed", "11", "--param", "episode.max_time=14"}));
  ASSERT_TRUE(obs.waitSimTime(1.0, 30s));

  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const auto end = std::chrono::steady_clock::now() + 4s;
  int rounds = 0;
  while (std::chrono::steady_clock::now() < end) {
    const double t = obs.simTime();
    const auto stamp = bd::toTimeMsg(t);
    const auto step = static_cast<std::uint64_t>(std::llround(t / 0.1));
    for (const std::array<double, 4>& f : std::vector<std::array<double, 4>>{
             {nan, 0, 0, 0}, {inf, -inf, 0, 0}, {1e12, -1e12, 1e300, -1e300}}) {
      berth_msgs::msg::ThrustCommand c;
      c.header().stamp(stamp);
      c.step(step);
      c.thrust(f);
      cmd_pub->publish(c);
    }
    berth_msgs::msg::ThrustCommand future;
    future.header().stamp(bd::toTimeMsg(t + 1000.0));
    future.thrust({6, 6, 6, 6});
    cmd_pub->publish(future);

    // One bad scan a round, in turn: the perception takes the newest scan only, so a burst of
    // them would leave it the last one (under load, every round).
    sensor_msgs::msg::LaserScan scan;
    scan.header().stamp(stamp);
    scan.angle_min(-3.14159f);
    scan.angle_increment(0.0017453f);
    scan.range_max(50.0f);
    scan.ranges(std::vector<float>(3600, std::numeric_limits<float>::quiet_NaN()));
    switch (rounds % 4) {
      case 0: scan.ranges(std::vector<float>(10, 5.0f)); break;                            // 10 rays
      case 1: break;                                                                       // all NaN
      case 2: scan.angle_increment(std::numeric_limits<float>::quiet_NaN()); break;        // bad angles
      default: scan.header().stamp(bd::toTimeMsg(t + 500.0)); break;                       // future
    }
    scan_pub->publish(scan);

    berth_msgs::msg::DockDetection nan_det;
    nan_det.header().stamp(stamp);
    nan_det.detected(true);
    nan_det.center().x(nan);
    nan_det.orientation(inf);
    det_pub->publish(nan_det);
    berth_msgs::msg::DockDetection future_det;
    future_det.header().stamp(bd::toTimeMsg(t + 1000.0));
    future_det.detected(true);
    future_det.center().x(30.0);
    future_det.entry().x(28.0);
    det_pub->publish(future_det);

    nav_msgs::msg::Odometry nan_odom;
    nan_odom.header().stamp(bd::toTimeMsg(static_cast<double>(step + 1) * 0.1));  // on the control grid
    nan_odom.pose().pose().position().x(nan);
    nan_odom.pose().pose().orientation().w(1.0);
    odom_pub->publish(nan_odom);
    ++rounds;
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_GT(rounds, 20);
  EXPECT_TRUE(procs.running(s.perception)) << tail(procs.log(s.perception));
  EXPECT_TRUE(procs.running(s.mppi)) << tail(procs.log(s.mppi));
  const auto code = procs.waitExit(s.sim, 60s);
  ASSERT_TRUE(code.has_value()) << tail(procs.log(s.sim));
  EXPECT_EQ(*code, 0) << tail(procs.log(s.sim));
  EXPECT_TRUE(procs.running(s.perception));
  EXPECT_TRUE(procs.running(s.mppi));

  const std::string sim_log = procs.log(s.sim), perc_log = procs.log(s.perception), mppi_log = procs.log(s.mppi);
  EXPECT_NE(sim_log.find("rejected a ThrustCommand with non-finite thrust"), std::string::npos) << tail(sim_log);
  EXPECT_NE(sim_log.find("clamped a ThrustCommand with thrust outside the thrusters' limits"), std::string::npos);
  EXPECT_NE(sim_log.find("rejected a ThrustCommand stamped"), std::string::npos);
  // A 10-ray scan is a (sparse) valid scan now that perception takes the geometry from each
  // LaserScan; the optional ray-count check is PerceptionProcess.MalformedScanIsAnswered...'s.
  EXPECT_NE(perc_log.find("angle_increment"), std::string::npos) << tail(perc_log);
  EXPECT_NE(perc_log.find("dropped a scan stamped"), std::string::npos) << tail(perc_log);
  EXPECT_NE(perc_log.find("ignored an Odometry sample with a non-finite pose"), std::string::npos);
  EXPECT_NE(mppi_log.find("rejected a DockDetection with a non-finite pose"), std::string::npos) << tail(mppi_log);
  EXPECT_NE(mppi_log.find("rejected a DockDetection stamped"), std::string::npos) << tail(mppi_log);
  EXPECT_NE(mppi_log.find("has non-finite values; answering zero thrust"), std::string::npos) << tail(mppi_log);
  // Rate-limited: a few lines for ~80 bad samples of each kind, not one each.
  const auto count = [](const std::string& log, const std::string& what) {
    std::size_t n = 0;
    for (auto p = log.find(what); p != std::string::npos; p = log.find(what, p + 1)) ++n;
    return n;
  };
  EXPECT_LE(count(sim_log, "non-finite thrust"), 5u);
  EXPECT_LE(count(perc_log, "rejected scan with 10 ranges"), 5u);
  EXPECT_LE(count(mppi_log, "non-finite pose"), 5u);

  const std::string csv = readTextFile(out + "/trajectory.csv");
  EXPECT_TRUE(allFinite(csv)) << "NaN/Inf in the trajectory";
  double max_speed = 0.0;
  for (const auto& r : csvRows(csv)) {
    ASSERT_GE(r.size(), 15u);
    max_speed = std::max(max_speed, std::hypot(r[4], r[5]));
    for (int i = 11; i < 15; ++i) EXPECT_LE(std::abs(r[static_cast<std::size_t>(i)]), 6.0 + 1e-6) << "actual thrust";
  }
  EXPECT_LT(max_speed, 3.0) << "huge thrusts were not saturated";
  const std::string result = readTextFile(out + "/result.json");
  EXPECT_EQ(result.find("nan"), std::string::npos) << result;
  EXPECT_EQ(result.find("\"outcome\":\"collision\""), std::string::npos) << result;
}
