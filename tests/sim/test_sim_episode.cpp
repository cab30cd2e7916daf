// EpisodeMonitor: docked after the hold, hold reset, collision, timeout, abort, seed_success and
// the metric JSON.
#include "berth/sim/episode.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace berth;
using namespace berth;
using namespace berth::sim;

namespace {
constexpr double kDt = 0.01;
const DockSpec kDock;

struct EpisodeRun {
  EpisodeMonitor m{EpisodeConfig{}, kDock, kDt};
  double t = 0.0;
  std::int64_t k = 0;
  void stepFor(double duration, const VesselState& s, bool contact = false, double clearance = 1.0) {
    const auto n = std::llround(duration / kDt);
    for (long long i = 0; i < n && !m.finished(); ++i) {
      t = static_cast<double>(++k) * kDt;
      m.update(t, s, Thrusts{1.0, 1.0, 0.0, 0.0}, clearance, contact);
    }
  }
};
const VesselState kAtDock{10.05, -5.0, degToRad(1.0), 0.01, 0.0, 0.0};
}  // namespace

TEST(Episode, DockedAfterHoldTime) {
  EpisodeRun r;
  r.m.reset({5, -5, 0, 0, 0, 0});
  r.stepFor(5.0, {6, -5, 0, 0.2, 0, 0});
  EXPECT_EQ(r.m.outcome(), EpisodeOutcome::running);
  r.stepFor(9.9, kAtDock);
  EXPECT_EQ(r.m.outcome(), EpisodeOutcome::running);
  r.stepFor(0.2, kAtDock);
  EXPECT_EQ(r.m.outcome(), EpisodeOutcome::docked);
  const auto m = r.m.metrics();
  EXPECT_NEAR(m.total_time, 5.01, 1e-9);  // the hold began at the first in-tolerance step
  EXPECT_NEAR(m.position_error, 0.05, 1e-12);
  EXPECT_NEAR(m.angle_error_deg, 1.0, 1e-9);
  EXPECT_TRUE(m.seed_success);
  EXPECT_NEAR(m.control_effort, 2.0 * m.sim_time, 1e-6);
}

TEST(Episode, HoldResetsWhenAToleranceBreaks) {
  EpisodeRun r;
  r.m.reset(kAtDock);
  r.stepFor(8.0, kAtDock);
  VesselState fast = kAtDock;
  fast.u = 0.03;  // speed tolerance 0.02
  r.stepFor(0.01, fast);
  EXPECT_LT(r.m.holdStart(), 0.0);
  r.stepFor(9.0, kAtDock);
  EXPECT_EQ(r.m.outcome(), EpisodeOutcome::running);
  r.stepFor(1.1, kAtDock);
  EXPECT_EQ(r.m.outcome(), EpisodeOutcome::docked);
  EXPECT_NEAR(r.m.metrics().total_time, 8.02, 1e-9);
  // Heading: 2 deg tolerance.
  EpisodeRun h;
  h.m.reset(kAtDock);
  VesselState turned = kAtDock;
  turned.psi = degToRad(2.5);
  h.stepFor(15.0, turned);
  EXPECT_EQ(h.m.outcome(), EpisodeOutcome::running);
}

TEST(Episode, ContactIsCollisionAndFinal) {
  EpisodeRun r;
  r.m.reset(kAtDock);
  r.stepFor(1.0, kAtDock);
  r.stepFor(0.01, kAtDock, true, 0.0);
  EXPECT_EQ(r.m.outcome(), EpisodeOutcome::collision);
  r.stepFor(20.0, kAtDock);
  EXPECT_EQ(r.m.outcome(), EpisodeOutcome::collision);
  EXPECT_NEAR(r.m.metrics().sim_time, 1.01, 1e-9);
  EXPECT_EQ(r.m.metrics().min_clearance, 0.0);
}

TEST(Episode, TimeoutAtMaxTime) {
  EpisodeRun r;
  r.m.reset({5, -5, 0, 0, 0, 0});
  r.stepFor(179.9, {5, -5, 0, 0, 0, 0});
  EXPECT_EQ(r.m.outcome(), EpisodeOutcome::running);
  r.stepFor(0.2, {5, -5, 0, 0, 0, 0});
  EXPECT_EQ(r.m.outcome(), EpisodeOutcome::timeout);
  EXPECT_NEAR(r.m.metrics().sim_time, 180.0, 1e-6);
  EXPECT_FALSE(r.m.metrics().seed_success);
}

TEST(Episode, SeedSuccessIsThePaperTest) {
  EpisodeRun r;
  r.m.reset(kAtDock);
  // Inside the paper's loose test but outside the docked tolerances.
  r.stepFor(1.0, {10.25, -5.0, degToRad(14.0), 0.09, 0.0, 0.09});
  auto m = r.m.metrics();
  EXPECT_TRUE(m.seed_success);
  r.stepFor(0.01, {10.25, -5.0, degToRad(16.0), 0.09, 0.0, 0.09});
  EXPECT_FALSE(r.m.metrics().seed_success);
  r.stepFor(0.01, {10.25, -5.0, 0.0, 0.0, 0.11, 0.0});
  EXPECT_FALSE(r.m.metrics().seed_success);
}

TEST(Episode, AbortKeepsReason) {
  EpisodeRun r;
  r.m.reset(kAtDock);
  r.m.abort("controller died");
  EXPECT_EQ(r.m.outcome(), EpisodeOutcome::aborted);
  EXPECT_NE(r.m.metrics().toJson().find("\"abort_reason\":\"controller died\""), std::string::npos);
}

TEST(Episode, PathMetricsAndZones) {
  EpisodeRun r;
  r.m.reset({6, -5, 0, 0, 0, 0});
  // Along the berth axis at 1 m/s; after 3 s (x = 9, inside the berth) a 0.3 m sideways jump.
  for (int i = 1; i <= 400; ++i) {
    r.t = i * kDt;
    const double x = 6.0 + i * kDt;
    const double y = i > 300 ? -4.7 : -5.0;
    r.m.update(r.t, {x, y, 0, 1.0, 0, 0}, Thrusts{}, i <= 100 ? 0.1 : 0.4, false);
  }
  const auto m = r.m.metrics();
  const double path = 399 * kDt + std::hypot(kDt, 0.3);
  EXPECT_NEAR(m.path_length, path, 1e-9);
  EXPECT_NEAR(m.path_efficiency, std::hypot(4.0, 0.3) / path, 1e-9);
  EXPECT_NEAR(m.lateral_deviation, 0.3, 1e-9);
  EXPECT_NEAR(m.time_in_critical, 1.0, 1e-9);
  EXPECT_NEAR(m.time_in_warning, 3.0, 1e-9);
  EXPECT_NEAR(m.min_clearance, 0.1, 1e-12);
  EXPECT_NEAR(m.velocity_stability, 0.0, 1e-12);
  EXPECT_NEAR(m.mean_jerk, 1.0 / kDt / kDt / 399.0, 1e-6);  // one jump from 0 to 1 m/s
}

TEST(Episode, ThrustSmoothnessPerControlStep) {
  EpisodeRun r;
  r.m.reset(kAtDock);
  r.m.recordControlStep({0, 0, 0, 0});
  r.m.recordControlStep({4, 0, 0, 0});
  r.m.recordControlStep({4, 0, 0, -4});
  EXPECT_NEAR(r.m.metrics().thrust_smoothness, 8.0 / 8.0, 1e-12);
}

TEST(Episode, JsonHasTheNamesAndNullForNonFinite) {
  EpisodeRun r;
  r.m.reset(kAtDock);
  r.m.setMissedDeadlines(3);
  const std::string j = r.m.metrics().toJson();  // no motion: path_efficiency undefined
  for (const char* key :
       {"outcome", "sim_time", "position_error", "angle_error_deg", "final_speed", "final_yaw_rate", "total_time",
        "path_length", "path_efficiency", "mean_jerk", "lateral_deviation", "velocity_stability", "min_clearance",
        "time_in_warning", "time_in_critical", "control_effort", "thrust_smoothness", "seed_success",
        "estop_time", "missed_deadlines"}) {
    EXPECT_NE(j.find(std::string("\"") + key + "\":"), std::string::npos) << key;
  }
  EXPECT_NE(j.find("\"path_efficiency\":null"), std::string::npos) << j;
  EXPECT_NE(j.find("\"missed_deadlines\":3"), std::string::npos) << j;
  EXPECT_NE(j.find("\"estop_time\":0.000,"), std::string::npos) << j;
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(j.back(), '}');
  EXPECT_EQ(j, r.m.metrics().toJson());
  r.m.setEstopTime(2.5);
  EXPECT_NE(r.m.metrics().toJson().find("\"estop_time\":2.500,"), std::string::npos);
}

TEST(Episode, TargetChoicesAreKeptInOrderOncePerChange) {
  EpisodeRun r;
  r.m.reset(kAtDock);
  r.m.noteTarget(0.2, "", "");  // nothing chosen yet: nothing kept
  EXPECT_EQ(r.m.targetCount(), 0u);
  EXPECT_EQ(r.m.metrics().toJson().find("\"targets\""), std::string::npos);
  r.m.noteTarget(1.0, "B1", "B1, the nearest free berth that fits");
  r.m.noteTarget(1.2, "B1", "B1, the nearest free berth that fits");  // unchanged: not kept again
  r.m.noteTarget(3.4, "B1", "B3 is occupied: keeping B1");            // same berth, new reason
  r.m.noteTarget(9.0, "B2", "B1 is \"occupied\": B2");
  ASSERT_EQ(r.m.targetCount(), 3u);
  const auto m = r.m.metrics();
  EXPECT_EQ(m.targets[1].reason, "B3 is occupied: keeping B1");
  EXPECT_DOUBLE_EQ(m.targets[2].t, 9.0);
  EXPECT_NE(m.toJson().find("\"targets\":[{\"t\":1.00,\"berth\":\"B1\",\"reason\":\"B1, the nearest free berth that fits\"},"
                            "{\"t\":3.40,\"berth\":\"B1\",\"reason\":\"B3 is occupied: keeping B1\"},"
                            "{\"t\":9.00,\"berth\":\"B2\",\"reason\":\"B1 is \\\"occupied\\\": B2\"}]"),
            std::string::npos)
      << m.toJson();
  r.m.reset(kAtDock);  // a new episode starts without choices
  EXPECT_EQ(r.m.targetCount(), 0u);
}
