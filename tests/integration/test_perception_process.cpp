// berth_sim + berth_perception over DDS: the /dock/detection published for the default dock,
// received by a subscriber in this test process, is within the accuracy targets, for the paper's
// LiDAR and for two common 2D sensors that only the simulator is told about.
#include "berth/common/dds.hpp"
#include "berth/core/geometry.hpp"
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

using namespace berth::testing;
using namespace std::chrono_literals;

namespace {

/// A 2D LiDAR as the simulator's lidar.* keys describe it, and the accuracy perception must reach
/// with it (every scan, and the median of the run).
struct LidarCase {
  const char* name;
  std::vector<std::string> sim_params;  // lidar.* overrides of berth_sim; none: the paper's 3600 rays
  double max_centre_err, max_angle_err_deg, median_centre_err, median_angle_err_deg;
};

/// The perception component is given no ray count: it takes each LaserScan's geometry (count,
/// angles, range limits) from the message, so a different sensor needs no perception setting.
void expectAccurateDetections(const LidarCase& lc) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir(std::string("perception_process_") + lc.name));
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
  std::vector<std::string> sim_args{"berth_sim", "--domain", d, "--start", "5,-4.5,15", "--param",
                                    "episode.max_time=4", "--param", "linger_s=0.5"};
  for (const auto& kv : lc.sim_params) sim_args.insert(sim_args.end(), {"--param", kv});
  const int sim = procs.start("sim", sim_args);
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
    EXPECT_LE(centre_err.back(), lc.max_centre_err);
    EXPECT_LE(angle_err_deg.back(), lc.max_angle_err_deg);
    EXPECT_LE(std::hypot(det.entry().x() - 8.0, det.entry().y() + 5.0), lc.max_centre_err + 0.02);
    EXPECT_EQ(det.walls().size(), 3u);
    EXPECT_GT(det.min_clearance(), 0.5);
  }
  ASSERT_FALSE(centre_err.empty()) << procs.log(perc);
  std::sort(centre_err.begin(), centre_err.end());
  std::sort(angle_err_deg.begin(), angle_err_deg.end());
  EXPECT_LE(centre_err[centre_err.size() / 2], lc.median_centre_err);
  EXPECT_LE(angle_err_deg[angle_err_deg.size() / 2], lc.median_angle_err_deg);
  EXPECT_GE(detected, static_cast<int>(got.size()) - 1);
  EXPECT_EQ(procs.log(perc).find("node.expected_rays"), std::string::npos) << procs.log(perc);
}

}  // namespace

// The paper's LiDAR (3600 rays, 50 m, sigma 0.1 m): the front-view targets (median 3 cm,
// 0.5 deg), every scan within twice that.
TEST(PerceptionProcess, PublishedDetectionOfDefaultDockIsAccurate) {
  expectAccurateDetections({"paper", {}, 0.06, 1.0, 0.03, 0.5});
}

// Common 2D sensors, told to the simulator only: a 360-ray 1-degree 12 m unit (sigma 3 cm) and a
// 270-degree 0.5-degree 20 m unit (sigma 2 cm, 541 rays). Sparser rays, less noise.
TEST(PerceptionProcess, DetectsWithA360RayTwelveMetreLidar) {
  expectAccurateDetections({"360_rays",
                            {"lidar.num_rays=360", "lidar.range_max=12", "lidar.noise_sigma=0.03"},
                            0.08, 1.5, 0.04, 0.75});
}

TEST(PerceptionProcess, DetectsWithA270DegreeHalfDegreeLidar) {
  expectAccurateDetections({"270_degrees",
                            {"lidar.num_rays=541", "lidar.angle_min=-2.35619449",
                             "lidar.angle_increment=0.00872664626", "lidar.range_max=20",
                             "lidar.noise_sigma=0.02"},
                            0.08, 1.5, 0.04, 0.75});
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
  // The ray-count check is an option (node.expected_rays, default 0: any count).
  const int perc = procs.start("perception", {"berth_perception", "--domain", std::to_string(domain.id()),
                                              "--param", "node.expected_rays=3600"});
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

// Issue #14, every berth in view (berths.survey): from the marina's basin the perception
// publishes every slip it tracks on /dock/detections with its size and occupancy, chooses the
// nearest free one, and takes another target at run time from /dock/target (a bad one refused).
TEST(PerceptionProcess, SurveyPublishesEveryBerthAndTakesATargetAtRunTime) {
  DomainLease domain;
  const std::string d = std::to_string(domain.id());
  ProcessGroup procs(testOutputDir("perception_survey"));
  berth::dds::Participant part(domain.id(), "berth_test_listener");
  std::mutex m;
  std::vector<berth_msgs::msg::BerthDetectionArray> arrays;
  std::vector<berth_msgs::msg::DockDetection> dets;
  auto sub = part.subscribe<berth_msgs::msg::BerthDetectionArray>(
      "/dock/detections", berth::dds::QosProfile::kDefault, [&](const auto& a, const auto&) {
        std::lock_guard<std::mutex> l(m);
        arrays.push_back(a);
      });
  auto dsub = part.subscribe<berth_msgs::msg::DockDetection>(
      "/dock/detection", berth::dds::QosProfile::kDefault, [&](const auto& det, const auto&) {
        std::lock_guard<std::mutex> l(m);
        dets.push_back(det);
      });
  std::vector<berth_msgs::msg::EpisodeStatus> episodes;
  auto esub = part.subscribe<berth_msgs::msg::EpisodeStatus>(
      "/episode", berth::dds::QosProfile::kLatched, [&](const auto& e, const auto&) {
        std::lock_guard<std::mutex> l(m);
        episodes.push_back(e);
      });
  auto target = part.publisher<std_msgs::msg::String>("/dock/target", berth::dds::QosProfile::kDefault);
  const int perc = procs.start("perception", {"berth_perception", "--domain", d, "--param", "berths.survey=true"});
  ASSERT_TRUE(procs.waitForLog(perc, "ready", 20s)) << procs.log(perc);
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", d});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 20s));
  // In real time (14 s at 5 scans/s), so that a target can be sent while it runs.
  const int sim = procs.start("sim", {"berth_sim", "--domain", d, "--realtime", "--start", "8,4,0", "--param",
                                      "world.file=marina", "--param", "world.target=any_free", "--param", "episode.max_time=14",
                                      "--param", "linger_s=0.5"});
  ASSERT_TRUE(procs.waitForLog(perc, "nearest free berth that fits", 60s)) << procs.log(perc);
  // The marina's slips (config/worlds/marina.yaml): centre, clear width, occupied.
  struct Truth {
    double x, y, clear;
    bool occupied;
  };
  const Truth truth[] = {{18.05, 6.25, 3.3, false}, {18.05, 3.0, 2.8, false}, {17.3, -0.6, 4.0, true},
                         {18.05, -4.45, 3.3, true}, {18.05, -7.7, 2.8, false}, {17.3, -11.3, 4.0, false}};
  const auto slipAt = [&](const berth_msgs::msg::BerthDetection& b) -> const Truth* {
    for (const Truth& c : truth) {
      if (std::hypot(b.center().x() - c.x, b.center().y() - c.y) < 0.3) return &c;
    }
    return nullptr;
  };
  // Ask for a free slip other than the one chosen, once one is reported.
  std::uint32_t asked = 0;
  for (int k = 0; k < 100 && asked == 0; ++k) {
    {
      std::lock_guard<std::mutex> l(m);
      if (!arrays.empty()) {
        for (const auto& b : arrays.back().berths()) {
          if (!b.occupied() && b.id() != arrays.back().target_id() && slipAt(b)) asked = b.id();
        }
      }
    }
    std::this_thread::sleep_for(100ms);
  }
  const auto listed = [&] {
    std::lock_guard<std::mutex> l(m);
    std::string out;
    for (const auto& b : arrays.empty() ? std::vector<berth_msgs::msg::BerthDetection>{} : arrays.back().berths())
      out += " B" + std::to_string(b.id()) + (b.occupied() ? " occupied" : " free") + " (" +
             std::to_string(b.center().x()) + ", " + std::to_string(b.center().y()) + ")";
    return out;
  };
  ASSERT_NE(asked, 0u) << listed() << "\n" << procs.log(perc);
  std_msgs::msg::String bad, rule;
  bad.data("S1");
  rule.data("B" + std::to_string(asked));
  target->publish(bad);
  target->publish(rule);
  ASSERT_EQ(procs.waitExit(sim, 120s).value_or(-1), 0) << procs.log(sim);
  EXPECT_NE(procs.log(perc).find("ignored /dock/target: expected nearest_free, nearest_alongside or a berth id"), std::string::npos)
      << procs.log(perc);
  EXPECT_NE(procs.log(perc).find("B" + std::to_string(asked) + " as asked"), std::string::npos) << procs.log(perc);
  std::lock_guard<std::mutex> l(m);
  ASSERT_GE(arrays.size(), 30u);
  const auto& last = arrays.back();
  EXPECT_EQ(last.header().frame_id(), "map");
  EXPECT_EQ(last.target_id(), asked);
  EXPECT_EQ(last.target_rule(), "B" + std::to_string(asked));
  ASSERT_GE(last.berths().size(), 2u);  // from one place, S1 and S2 at least (occupied slips seen from outside are missed most)
  const berth_msgs::msg::BerthDetection* chosen = nullptr;
  int unmatched = 0;
  for (const auto& b : last.berths()) {
    if (b.type() == berth_msgs::msg::BerthDetection_Constants::TYPE_ALONGSIDE) continue;  // A1 (BerthSurvey.*)
    const Truth* t = slipAt(b);
    if (!t) {  // the survey still reports a berth where there is none in some views (docs/perception.md)
      std::printf("B%u at (%.2f, %.2f) is no slip of the marina\n", b.id(), b.center().x(), b.center().y());
      ++unmatched;
      continue;
    }
    EXPECT_EQ(b.occupied(), t->occupied) << "B" << b.id();
    if (b.size_measured()) EXPECT_NEAR(b.clear_width(), t->clear, 0.1) << "B" << b.id();
    if (b.id() == asked) chosen = &b;
  }
  EXPECT_LE(unmatched, 1);
  ASSERT_NE(chosen, nullptr);
  // /dock/detection carries the berth asked for.
  ASSERT_FALSE(dets.empty());
  EXPECT_TRUE(dets.back().detected());
  EXPECT_NEAR(dets.back().center().x(), chosen->center().x(), 0.1);
  EXPECT_NEAR(dets.back().center().y(), chosen->center().y(), 0.1);
  // ... with the choice and its reason, which the simulator reports on /episode and in its log.
  const std::string id = "B" + std::to_string(asked);
  EXPECT_EQ(dets.back().berth_id(), id);
  EXPECT_NE(dets.back().target_reason().find(id + " as asked"), std::string::npos) << dets.back().target_reason();
  ASSERT_FALSE(episodes.empty());
  EXPECT_EQ(episodes.back().target(), id);
  EXPECT_EQ(episodes.back().target_reason(), dets.back().target_reason());
  EXPECT_FALSE(episodes.back().berth().empty());  // world.target=any_free: the berth judged
  EXPECT_NE(procs.log(sim).find("the perception's target is " + id + " ("), std::string::npos) << procs.log(sim);
}
