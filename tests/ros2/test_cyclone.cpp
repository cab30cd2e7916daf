// A second DDS vendor, as ROS 2 users run rmw_cyclonedds: Eclipse Cyclone DDS participants with
// types that idlc generated from Berth's own IDL (at build time, final / XCDR1) under the ROS 2
// type names, talking to the Fast DDS components:
//   - a Cyclone subscriber reads /scan, /odom and /cmd_thrust of berth_sim + a Fast DDS
//     controller and checks the values (and that they equal what a Fast DDS subscriber sees);
//   - a Cyclone controller answers /odom with ThrustCommand (step = round(t / 0.1)) and drives
//     berth_sim: the trajectory equals the library's run of the same thrust;
//   - a DockDetection from a Berth publisher arrives intact (nested sequences, fixed arrays).
#include "process_harness.hpp"

#include <gtest/gtest.h>

#ifdef BERTH_HAVE_CYCLONE
#include "berth/common/dds.hpp"
#include "berth/core/parameters.hpp"
#include "berth/sim/simulator.hpp"
#include "cyclone_probe.hpp"

#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

using namespace berth::testing;
using namespace std::chrono_literals;
namespace bd = berth::dds;
namespace bc = berth::cyclone;

namespace {

std::vector<std::string> simArgs(const DomainLease& d, const std::string& out, const std::string& max_time,
                                 int extra_readers = 0) {
  return {"berth_sim", "--domain", std::to_string(d.id()), "--start", "2,-6,10", "--out", out,
          "--param", "lockstep.require_perception=false", "--param", "episode.max_time=" + max_time,
          "--param", "linger_s=0.5", "--param", "lockstep.startup_timeout_s=20",
          "--param", "lockstep.extra_readers=" + std::to_string(extra_readers)};
}

const std::array<double, 4> kThrust{4, 3, 1, -0.5};

}  // namespace

TEST(CycloneInterop, SubscribesToScanOdomAndCmdThrustOfRunningSystem) {
  DomainLease domain;
  bc::Probe cy(domain.id());
  cy.subscribeOdom();
  cy.subscribeScan();
  cy.subscribeCmd();
  // A Fast DDS subscriber beside it, to compare the values the two vendors decode.
  std::mutex m;
  std::map<std::int64_t, nav_msgs::msg::Odometry> fast_odom;
  bd::Participant fast(domain.id(), "fast_probe");
  auto fsub = fast.subscribe<nav_msgs::msg::Odometry>("/odom", bd::QosProfile::kDefault, [&](const auto& o, const auto&) {
    std::lock_guard<std::mutex> l(m);
    fast_odom[std::llround(bd::fromTimeMsg(o.header().stamp()) * 1e3)] = o;
  });
  // ... and on /scan, so that the simulator can wait for both probes (lockstep.extra_readers=2)
  // before its first step: in lockstep it runs the 3 s in a fraction of a second, and a probe
  // still discovering it missed every sample (fresh-clone CI J, a loaded machine).
  auto fscan = fast.subscribe<sensor_msgs::msg::LaserScan>("/scan", bd::QosProfile::kSensorData, [](const auto&, const auto&) {});

  ProcessGroup procs(testOutputDir("cyclone_subscriber"));
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", std::to_string(domain.id()),
                                             "--thrust", "4,3,1,-0.5"});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 10s)) << procs.log(ctl);
  std::this_thread::sleep_for(1s);  // Cyclone and Fast DDS discover each other (SPDP over UDP)
  const int sim = procs.start("sim", simArgs(domain, procs.logDir() + "/run", "3", 2));

  std::vector<bc::Odom> odom;
  std::vector<bc::Scan> scans;
  std::vector<bc::Cmd> cmds;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  auto drain = [&] {
    for (auto& o : cy.takeOdom()) odom.push_back(o);
    for (auto& s : cy.takeScan()) scans.push_back(s);
    for (auto& c : cy.takeCmd()) cmds.push_back(c);
  };
  while (procs.running(sim) && std::chrono::steady_clock::now() < deadline) {
    drain();
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_EQ(procs.waitExit(sim, 10s).value_or(-1), 0) << procs.log(sim);
  std::this_thread::sleep_for(200ms);
  drain();

  EXPECT_GT(odom.size(), 100u);  // 3 s at 50 Hz
  double last_t = -1;
  for (const auto& o : odom) {
    EXPECT_EQ(o.frame_id, "map");
    EXPECT_EQ(o.child_frame_id, "base_link");
    EXPECT_GT(o.t, last_t);
    last_t = o.t;
    EXPECT_NEAR(o.qx * o.qx + o.qy * o.qy + o.qz * o.qz + o.qw * o.qw, 1.0, 1e-9);
  }
  ASSERT_FALSE(odom.empty());
  EXPECT_GT(std::hypot(odom.back().x - 2.0, odom.back().y + 6.0), 0.05) << "the vessel did not move";

  EXPECT_GE(scans.size(), 5u);  // best effort, ~10 Hz of sim time
  for (const auto& s : scans) {
    EXPECT_EQ(s.frame_id, "lidar");
    EXPECT_LT(s.angle_min, s.angle_max);
    EXPECT_GT(s.angle_increment, 0.0f);
    ASSERT_GT(s.ranges.size(), 10u);
    EXPECT_NEAR(s.angle_min + s.angle_increment * static_cast<float>(s.ranges.size() - 1), s.angle_max,
                1.5 * s.angle_increment);
    std::size_t hits = 0;
    for (float r : s.ranges) {
      EXPECT_TRUE(std::isinf(r) || std::isnan(r) || (r >= s.range_min && r <= s.range_max)) << r;
      if (std::isfinite(r)) ++hits;
    }
    EXPECT_GT(hits, 0u) << "a scan with no return at all";
  }

  EXPECT_GE(cmds.size(), 25u);  // one per 0.1 s control step
  for (const auto& c : cmds) {
    EXPECT_EQ(c.frame_id, "base_link");
    EXPECT_EQ(c.step, static_cast<std::uint64_t>(std::llround((c.sec + 1e-9 * c.nanosec) / 0.1)));
    EXPECT_EQ(c.thrust, kThrust);
  }

  // Same samples, same values through both vendors.
  std::lock_guard<std::mutex> l(m);
  std::size_t compared = 0;
  for (const auto& o : odom) {
    auto it = fast_odom.find(std::llround(o.t * 1e3));
    if (it == fast_odom.end()) continue;
    ++compared;
    EXPECT_EQ(o.x, it->second.pose().pose().position().x());
    EXPECT_EQ(o.y, it->second.pose().pose().position().y());
    EXPECT_EQ(o.u, it->second.twist().twist().linear().x());
  }
  EXPECT_GT(compared, 100u);
}

TEST(CycloneInterop, CycloneControllerDrivesSim) {
  DomainLease domain;
  bc::Probe cy(domain.id());
  cy.subscribeOdom();
  cy.advertiseCmd();
  ProcessGroup procs(testOutputDir("cyclone_controller"));
  const std::string out = procs.logDir() + "/run";
  const int sim = procs.start("sim", simArgs(domain, out, "4"));
  std::int64_t last = -1;
  std::uint64_t answered = 0;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (procs.running(sim) && std::chrono::steady_clock::now() < deadline) {
    for (const auto& o : cy.takeOdom()) {
      const auto step = static_cast<std::int64_t>(std::llround(o.t / 0.1));
      if (std::abs(o.t - static_cast<double>(step) * 0.1) > 1e-6 || step <= last) continue;
      last = step;
      const auto stamp = bd::toTimeMsg(o.t);
      ASSERT_TRUE(cy.publishCmd({stamp.sec(), stamp.nanosec(), "base_link", static_cast<std::uint64_t>(step), kThrust}));
      ++answered;
    }
    std::this_thread::sleep_for(1ms);
  }
  const auto code = procs.waitExit(sim, 10s);
  ASSERT_TRUE(code.has_value()) << procs.log(sim);
  ASSERT_EQ(*code, 0) << procs.log(sim);
  EXPECT_GE(answered, 40u);
  const std::string result = readTextFile(out + "/result.json");
  EXPECT_NE(result.find("\"outcome\":\"timeout\""), std::string::npos) << result;
  EXPECT_NE(result.find("\"missed_deadlines\":0}"), std::string::npos) << result << procs.log(sim);

  // The library run of the same constant thrust: the sim obeyed the Cyclone controller exactly.
  berth::params::Parameters p("berth_sim");
  p.loadFile(std::string(BERTH_CONFIG_DIR) + "/berth_sim.yaml");
  p.setOverride("episode.max_time=4");
  berth::sim::Simulator lib(berth::sim::simulatorConfigFromParameters(p));
  lib.reset({2.0, -6.0, berth::degToRad(10.0)});
  std::string expected = berth::sim::Simulator::trajectoryCsvHeader();
  const berth::Thrusts cmd{kThrust[0], kThrust[1], kThrust[2], kThrust[3]};
  while (!lib.episode().finished()) {
    lib.appendTrajectoryCsvRow(expected);
    lib.recordControlStep(cmd);
    for (int i = 0; i < 10 && !lib.episode().finished(); ++i) lib.step(cmd);
  }
  lib.appendTrajectoryCsvRow(expected);
  EXPECT_EQ(readTextFile(out + "/trajectory.csv"), expected);
}

// berth_perception is being written elsewhere: a Berth-side publisher stands in for it.
TEST(CycloneInterop, DockDetectionFromBerthPublisherArrivesIntact) {
  DomainLease domain;
  bc::Probe cy(domain.id());
  cy.subscribeDetection();
  bd::Participant fast(domain.id(), "detection_publisher");
  auto pub = fast.publisher<berth_msgs::msg::DockDetection>("/dock/detection", bd::QosProfile::kDefault);
  berth_msgs::msg::DockDetection d;
  d.header().stamp(bd::toTimeMsg(12.3));
  d.header().frame_id("map");
  d.detected(true);
  d.measured(false);
  d.center().x(1.5);
  d.center().y(-2.25);
  d.orientation(0.75);
  d.entry().x(4.0);
  for (int i = 0; i < 3; ++i) {
    berth_msgs::msg::WallSegment w;
    w.start().x(i);
    w.end().y(10.0 + i);
    w.role(static_cast<std::uint8_t>(i + 1));
    w.clearance(0.5 * i);
    w.num_points(static_cast<std::uint32_t>(100 + i));
    d.walls().push_back(w);
  }
  d.min_clearance(std::numeric_limits<double>::infinity());
  d.quality(0.875);
  for (std::size_t i = 0; i < 9; ++i) d.pose_covariance()[i] = 0.01 * static_cast<double>(i);
  d.num_points(321);
  d.visible_walls(3);
  d.age(0.2);
  d.processing_time_ms(1.25f);

  std::vector<bc::Detection> got;
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (got.empty() && std::chrono::steady_clock::now() < deadline) {
    if (pub->matched() > 0) pub->publish(d);
    std::this_thread::sleep_for(50ms);
    got = cy.takeDetection();
  }
  ASSERT_FALSE(got.empty()) << "no DockDetection reached the Cyclone reader";
  const auto& c = got.front();
  EXPECT_EQ(c.frame_id, "map");
  EXPECT_EQ(c.sec, 12);
  EXPECT_TRUE(c.detected);
  EXPECT_FALSE(c.measured);
  EXPECT_EQ(c.center_x, 1.5);
  EXPECT_EQ(c.center_y, -2.25);
  EXPECT_EQ(c.orientation, 0.75);
  EXPECT_EQ(c.entry_x, 4.0);
  ASSERT_EQ(c.walls.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(c.walls[i].start_x, static_cast<double>(i));
    EXPECT_EQ(c.walls[i].end_y, 10.0 + static_cast<double>(i));
    EXPECT_EQ(c.walls[i].role, i + 1);
    EXPECT_EQ(c.walls[i].clearance, 0.5 * static_cast<double>(i));
    EXPECT_EQ(c.walls[i].num_points, 100 + i);
  }
  EXPECT_TRUE(std::isinf(c.min_clearance));
  EXPECT_EQ(c.quality, 0.875);
  for (std::size_t i = 0; i < 9; ++i) EXPECT_EQ(c.pose_covariance[i], d.pose_covariance()[i]);
  EXPECT_EQ(c.num_points, 321u);
  EXPECT_EQ(c.visible_walls, 3u);
  EXPECT_EQ(c.age, 0.2);
  EXPECT_EQ(c.processing_time_ms, 1.25f);
}

#else

TEST(CycloneInterop, Unavailable) { GTEST_SKIP() << BERTH_CYCLONE_MISSING; }

#endif
