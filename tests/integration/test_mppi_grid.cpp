// berth_mppi on a real boat's odometry: a GNSS/INS publishes at its own rate and phase, not on
// the 0.1 s control grid. The controller must answer the first sample after each tick, once per
// tick (berth/core/control_grid.hpp) — before, it answered only stamps exactly on the grid, so on
// a boat it would never have commanded anything.
#include "berth/common/conversions.hpp"
#include "berth/common/dds.hpp"
#include "berth/core/control_grid.hpp"
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

using namespace berth::testing;
using namespace std::chrono_literals;
namespace bd = berth::dds;

TEST(ControlGrid, StepOfAStamp) {
  EXPECT_EQ(berth::controlStepOf(0.0, 0.1), 0);
  EXPECT_EQ(berth::controlStepOf(0.3, 0.1), 3);  // 0.3 / 0.1 = 2.9999999999999996
  EXPECT_EQ(berth::controlStepOf(0.2999995, 0.1), 3);
  EXPECT_EQ(berth::controlStepOf(0.313, 0.1), 3);
  EXPECT_EQ(berth::controlStepOf(0.399, 0.1), 3);
  EXPECT_EQ(berth::controlStepOf(12.0, 0.1), 120);
}

TEST(MppiProcess, AnswersOffGridOdometryOncePerControlStep) {
  DomainLease domain;  // first: released after every process of the test has stopped
  ProcessGroup procs(testOutputDir("mppi_off_grid"));
  bd::Participant part(domain.id(), "berth_test_gnss");
  auto odom = part.publisher<nav_msgs::msg::Odometry>("/odom", bd::QosProfile::kDefault);
  std::mutex m;
  std::vector<std::pair<std::uint64_t, double>> answers;  // step, stamp
  auto sub = part.subscribe<berth_msgs::msg::ThrustCommand>(
      "/cmd_thrust", bd::QosProfile::kDefault, [&](const berth_msgs::msg::ThrustCommand& c, const auto&) {
        std::lock_guard<std::mutex> l(m);
        answers.emplace_back(c.step(), bd::fromTimeMsg(c.header().stamp()));
      });
  const int mppi = procs.start("mppi", {"berth_mppi", "--domain", std::to_string(domain.id()), "--true-dock",
                                        "10,-5,0", "--param", "sync.lockstep=false"});
  ASSERT_TRUE(procs.waitForLog(mppi, "ready", 20s)) << procs.log(mppi);
  for (int i = 0; i < 200 && (odom->matched() == 0 || sub->matched() == 0); ++i) std::this_thread::sleep_for(20ms);
  // 40 Hz with a 7 ms phase: stamps 0.007, 0.032, 0.057, ... never on the 0.1 s grid.
  const double rate_dt = 0.025, phase = 0.007;
  const int samples = 120;  // 3 s
  for (int k = 0; k < samples; ++k) {
    const double t = phase + k * rate_dt;
    nav_msgs::msg::Odometry o;
    o.header().stamp(bd::toTimeMsg(t));
    o.header().frame_id("map");
    o.child_frame_id("base_link");
    o.pose().pose(bd::toPose({2.0, -6.0, 0.0}));
    odom->publish(o);
    std::this_thread::sleep_for(25ms);
  }
  std::this_thread::sleep_for(500ms);
  procs.signal(mppi, SIGTERM);
  EXPECT_TRUE(procs.waitExit(mppi, 10s).has_value());
  std::lock_guard<std::mutex> l(m);
  ASSERT_GE(answers.size(), 25u) << "about one answer per 0.1 s of the 3 s\n" << procs.log(mppi);
  for (std::size_t i = 0; i < answers.size(); ++i) {
    const auto [step, stamp] = answers[i];
    // Each answer is the first sample after its tick: within one odometry period of it.
    EXPECT_GE(stamp, step * 0.1 - 1e-9) << i;
    EXPECT_LT(stamp, step * 0.1 + rate_dt + 1e-9) << i;
    if (i > 0) {
      EXPECT_EQ(step, answers[i - 1].first + 1) << "one answer per step, none skipped: " << i;
    }
  }
}
