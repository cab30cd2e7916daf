// berth_sim + berth_perception over DDS: the /dock/detection published for the default dock,
// received by a subscriber in this test process, is within the accuracy targets.
#include "berth/common/dds.hpp"
#include "berth/core/geometry.hpp"
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <thread>

using namespace berth::testing;
using namespace std::chrono_literals;

TEST(PerceptionProcess, PublishedDetectionOfDefaultDockIsAccurate) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir("perception_process"));
  berth::dds::Participant part(domain.id(), "berth_test_listener");
  std::mutex m;
  std::vector<berth_msgs::msg::DockDetection> got;
  auto sub = part.subscribe<berth_msgs::msg::DockDetection>(
      "/dock/detection", berth::dds::QosProfile::kDefault,
      [&](const berth_msgs::msg::DockDetection& det, const auto&) {
        std::lock_guard<std::mutex> l(m);
        got.push_back(det);
      });
  const int perc = procs.start("perception", {"berth_perception", "--domain", d});
  ASSERT_TRUE(procs.waitForLog(perc, "ready", 20s)) << procs.log(perc);
  // A zero-thrust controller keeps the vessel still in front of the dock for 4 s (20 scans).
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", d});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 20s));
  const int sim = procs.start("sim", {"berth_sim", "--domain", d, "--start", "5,-4.5,15", "--param",
                                      "episode.max_time=4", "--param", "linger_s=0.5"});
  ASSERT_EQ(procs.waitExit(sim, 120s).value_or(-1), 0) << procs.log(sim);
  EXPECT_EQ(procs.log(sim).find("missed deadline:"), std::string::npos) << procs.log(sim);
  std::lock_guard<std::mutex> l(m);
  ASSERT_GE(got.size(), 20u) << procs.log(perc);
  int detected = 0;
  std::vector<double> centre_err, angle_err_deg;
  for (const auto& det : got) {
    EXPECT_EQ(det.header().frame_id(), "map");
    if (!det.detected()) continue;
    ++detected;
    centre_err.push_back(std::hypot(det.center().x() - 10.0, det.center().y() + 5.0));
    angle_err_deg.push_back(std::abs(berth::wrapAngle(det.orientation())) * 180.0 / M_PI);
    EXPECT_LE(centre_err.back(), 0.06);     // every scan: within twice the median target
    EXPECT_LE(angle_err_deg.back(), 1.0);
    EXPECT_LE(std::hypot(det.entry().x() - 8.0, det.entry().y() + 5.0), 0.08);
    EXPECT_EQ(det.walls().size(), 3u);
    EXPECT_GT(det.min_clearance(), 0.5);
  }
  ASSERT_FALSE(centre_err.empty());
  std::sort(centre_err.begin(), centre_err.end());
  std::sort(angle_err_deg.begin(), angle_err_deg.end());
  EXPECT_LE(centre_err[centre_err.size() / 2], 0.03);  // the front-view targets (median)
  EXPECT_LE(angle_err_deg[angle_err_deg.size() / 2], 0.5);
  EXPECT_GE(detected, static_cast<int>(got.size()) - 1);
}

TEST(PerceptionProcess, MalformedScanIsAnsweredNotDetectedWithWarning) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("perception_bad_scan"));
  berth::dds::Participant part(domain.id(), "berth_test_scanner");
  auto scan_pub = part.publisher<sensor_msgs::msg::LaserScan>("/scan", berth::dds::QosProfile::kSensorData);
  auto odom_pub = part.publisher<nav_msgs::msg::Odometry>("/odom", berth::dds::QosProfile::kDefault);
  std::mutex m;
  std::vector<berth_msgs::msg::DockDetection> got;
  auto sub = part.subscribe<berth_msgs::msg::DockDetection>(
      "/dock/detection", berth::dds::QosProfile::kDefault,
      [&](const berth_msgs::msg::DockDetection& det, const auto&) {
        std::lock_guard<std::mutex> l(m);
        got.push_back(det);
      });
  const int perc = procs.start("perception", {"berth_perception", "--domain", std::to_string(domain.id())});
  ASSERT_TRUE(procs.waitForLog(perc, "ready", 20s));
  for (int i = 0; i < 200 && (scan_pub->matched() == 0 || sub->matched() == 0); ++i) std::this_thread::sleep_for(50ms);
  std::this_thread::sleep_for(300ms);
  sensor_msgs::msg::LaserScan s;
  s.angle_min(-3.14159f);
  s.angle_increment(0.01f);
  s.range_max(50.0f);
  s.ranges(std::vector<float>(100, std::nanf("")));  // wrong length
  s.header().stamp().sec(1);
  scan_pub->publish(s);
  for (int i = 0; i < 100; ++i) {
    {
      std::lock_guard<std::mutex> l(m);
      if (!got.empty()) break;
    }
    std::this_thread::sleep_for(50ms);
  }
  std::lock_guard<std::mutex> l(m);
  ASSERT_EQ(got.size(), 1u) << procs.log(perc);
  EXPECT_FALSE(got[0].detected());
  EXPECT_EQ(got[0].header().stamp().sec(), 1);
  EXPECT_TRUE(procs.running(perc));
  EXPECT_NE(procs.log(perc).find("expected 3600 (node.expected_rays)"), std::string::npos) << procs.log(perc);
}
