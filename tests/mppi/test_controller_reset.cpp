// Controller::reset() is a new episode: after any history, the same inputs give the same
// commands, bit for bit, as a Controller just constructed. berth_mppi relies on it when the
// simulator runs episodes back to back (berth_sim --episodes): a campaign's episode must equal a
// fresh run with its seed. The config turns on every part that keeps state across cycles: the
// adaptive temperature, the warm start, the disturbance observer with feed-forward, the state
// filter, the latency prediction, the dock averaging, the entrance latch.
#include "closed_loop.hpp"

#include <gtest/gtest.h>

#include <cstring>

using namespace berth;
using namespace berth::mppi;

namespace {

ControllerConfig statefulConfig() {
  return loop::loadConfig(defaultConfigFile(Profile::kBerth),
                          // 512 x 32 rollouts instead of the profile's 2048 x 64: reset() does not
                          // depend on the size, and the ASan stage runs this 60x slower.
                          {"mppi.threads=2", "mppi.samples=512", "mppi.horizon=32", "filter.enabled=true", "supervisor.observer_feedforward=true",
                           "supervisor.observer_time_constant=0.15", "latency.odometry_delay=0.1",
                           "latency.command_latency=0.1", "waves.enabled=true", "waves.warmup=1"});
}

// `cycles` control cycles of a closed loop on the one model from `start` (a constant push
// stands in for current and wind, so the observer has something to learn), the dock estimate
// jittered per cycle; returns every command and the temperature after each cycle.
std::vector<double> drive(Controller& ctrl, VesselState s, int cycles, double push) {
  const VesselParams vp;
  const ThrusterLayout layout = ThrusterLayout::vesselDefault();
  DockEstimate dock = loop::defaultDock();
  const Pose2 dock_pose = dock.dock;
  Thrusts actual{}, command{};
  std::vector<double> out;
  for (int c = 0; c < cycles; ++c) {
    dock.dock = {dock_pose.x + 0.01 * std::sin(0.7 * c), dock_pose.y + 0.01 * std::cos(1.3 * c),
                 dock_pose.psi + 0.002 * std::sin(0.9 * c)};
    dock.age = 0.1 * (c % 2);
    const ControlResult r = ctrl.compute(s, actual, dock, std::uint64_t(c));
    command = r.thrusts;
    for (double f : command) out.push_back(f);
    out.push_back(ctrl.optimizer().lambda());
    for (int i = 0; i < 10; ++i) {
      layout.updateActual(actual, command, 0.01);
      BodyForce f = layout.toBodyForce(actual);
      f.X += push * std::cos(s.psi);
      f.Y -= push * std::sin(s.psi);
      vesselStepRk4(vp, s, f, 0.01);
    }
  }
  return out;
}

bool bitwiseEqual(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(ControllerReset, AResetControllerCommandsAsANewOne) {
  const ControllerConfig cfg = statefulConfig();
  const VesselParams vp;
  const ThrusterLayout layout = ThrusterLayout::vesselDefault();
  const VesselState episode2{6.0, -3.0, 1.2, 0.0, 0.0, 0.0};

  Controller fresh(cfg, vp, layout);
  const auto want = drive(fresh, episode2, 40, 3.0);

  Controller reused(cfg, vp, layout);
  const auto first = drive(reused, {9.0, 1.5, -2.0, 0.3, 0.0, 0.1}, 120, -4.0);  // another episode first
  ASSERT_FALSE(bitwiseEqual(std::vector<double>(first.begin(), first.begin() + want.size()), want))
      << "the two episodes must differ, or the test shows nothing";
  reused.reset();
  const auto got = drive(reused, episode2, 40, 3.0);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_EQ(got[i], want[i]) << "cycle " << i / 5 << (i % 5 == 4 ? ", temperature" : ", thrust " + std::to_string(i % 5))
                               << ": after reset() the controller still remembers the first episode";
  }
}

// Without the reset the history shows: the check above is not vacuous.
TEST(ControllerReset, WithoutResetTheHistoryChangesTheCommands) {
  const ControllerConfig cfg = statefulConfig();
  const VesselParams vp;
  const ThrusterLayout layout = ThrusterLayout::vesselDefault();
  const VesselState episode2{6.0, -3.0, 1.2, 0.0, 0.0, 0.0};
  Controller fresh(cfg, vp, layout);
  const auto want = drive(fresh, episode2, 40, 3.0);
  Controller reused(cfg, vp, layout);
  drive(reused, {9.0, 1.5, -2.0, 0.3, 0.0, 0.1}, 120, -4.0);
  EXPECT_FALSE(bitwiseEqual(drive(reused, episode2, 40, 3.0), want));
}

}  // namespace
