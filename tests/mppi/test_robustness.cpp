// Robustness pieces of the controller (issue #13): the prediction over known delays, failed
// thrusters held in the rollouts, and docking with three working thrusters.
#include "realism_loop.hpp"

#include "berth/mppi/optimizer.hpp"
#include "berth/mppi/tools/latency_compensator.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace berth;
using namespace berth::mppi;

namespace {

ControllerConfig robustConfig(const std::vector<std::string>& o = {}) {
  std::vector<std::string> all{"mppi.threads=1"};
  all.insert(all.end(), o.begin(), o.end());
  return loop::loadConfig(defaultConfigFile(Profile::kBerth), all);
}

Thrusts testCommand(int n) {
  return {4.0 * std::sin(0.3 * n), 3.0 * std::cos(0.2 * n), 2.0 * std::sin(0.5 * n + 1.0), -1.5 + 0.1 * (n % 7)};
}

// The plant: the one model at 0.01 s, the thrusters' lag, commands acting `delay` after their cycle.
void checkPredictionOverDelay(double odom_delay, double command_latency) {
  const VesselParams vp;
  const ThrusterLayout layout = ThrusterLayout::vesselDefault();
  const double d = odom_delay + command_latency;
  LatencyCompensator lc({odom_delay, command_latency, 10}, vp, layout, 0.1);
  lc.reset({});
  std::vector<VesselState> truth;
  std::vector<Thrusts> thrust;
  VesselState s{1.0, -2.0, 0.4, 0.0, 0.0, 0.0};
  Thrusts a{};
  const int cycles = 40;
  std::vector<Thrusts> cmd;
  for (int n = 0; n < cycles + 10; ++n) cmd.push_back(testCommand(n));
  for (int i = 0; i <= (cycles + 5) * 10; ++i) {
    truth.push_back(s);
    thrust.push_back(a);
    const double t = i * 0.01;
    Thrusts acting{};
    for (int n = 0; n < int(cmd.size()); ++n) {
      if (n * 0.1 + d <= t + 1e-9) acting = cmd[std::size_t(n)];
    }
    layout.updateActual(a, acting, 0.01);
    vesselStepRk4(vp, s, layout.toBodyForce(a), 0.01);
  }
  const int ahead = int(std::lround(d / 0.01));
  for (int n = 0; n < cycles; ++n) {
    const Thrusts& at = lc.advanceTo(n * 0.1, {});
    for (int j = 0; j < 4; ++j) ASSERT_NEAR(at[j], thrust[std::size_t(n * 10)][j], 1e-9) << "cycle " << n;
    const PredictedState p = lc.predict(truth[std::size_t(n * 10)], {}, 0.0, 0.0, 0.0);
    const VesselState& want = truth[std::size_t(n * 10 + ahead)];
    EXPECT_NEAR(p.state.x, want.x, 1e-9) << "cycle " << n;
    EXPECT_NEAR(p.state.y, want.y, 1e-9);
    EXPECT_NEAR(p.state.psi, want.psi, 1e-9);
    EXPECT_NEAR(p.state.u, want.u, 1e-9);
    EXPECT_NEAR(p.state.v, want.v, 1e-9);
    EXPECT_NEAR(p.state.r, want.r, 1e-9);
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(p.actual[j], thrust[std::size_t(n * 10 + ahead)][j], 1e-9);
    lc.record(n * 0.1, cmd[std::size_t(n)]);
  }
}

}  // namespace

TEST(LatencyCompensator, PredictionOverTheDelaysMatchesTheModel) {
  checkPredictionOverDelay(0.1, 0.1);   // moderate: 2 control periods
  checkPredictionOverDelay(0.2, 0.2);   // harsh
  checkPredictionOverDelay(0.05, 0.1);  // not a whole number of periods
}

TEST(LatencyCompensator, NoDelayIsTheMeasurement) {
  LatencyCompensator lc({}, VesselParams{}, ThrusterLayout::vesselDefault(), 0.1);
  EXPECT_FALSE(lc.active());
  lc.reset({1.0, 2.0, 3.0, 4.0});
  lc.advanceTo(0.0, {});
  const VesselState m{1, 2, 0.3, 0.2, -0.1, 0.05};
  const PredictedState p = lc.predict(m, {}, 1.0, 1.0, 0.1);
  EXPECT_EQ(p.state.x, m.x);
  EXPECT_EQ(p.state.u, m.u);
  EXPECT_EQ(p.actual[3], 4.0);
}

TEST(LatencyCompensator, AFailedThrusterDeliversItsStuckThrust) {
  const ThrusterLayout layout = ThrusterLayout::vesselDefault();
  LatencyCompensator lc({0.1, 0.1, 10}, VesselParams{}, layout, 0.1);
  lc.reset({});
  ThrusterHealth h;
  h.failed[2] = true;
  h.stuck[2] = 2.5;
  for (int n = 0; n < 5; ++n) {
    lc.advanceTo(n * 0.1, h);
    lc.record(n * 0.1, {-6.0, -6.0, -6.0, -6.0});
  }
  const PredictedState p = lc.predict({0, 0, 0, 0, 0, 0}, h, 0.0, 0.0, 0.0);
  EXPECT_EQ(p.actual[2], 2.5);
  EXPECT_LT(p.actual[0], -3.0);
}

TEST(Optimizer, AFailedThrusterIsHeldAtItsStuckValueInEveryRollout) {
  auto cfg = robustConfig({"mppi.samples=256", "mppi.horizon=30"});
  const ThrusterLayout layout = ThrusterLayout::vesselDefault();
  Optimizer opt(cfg.optimizer, cfg.critics, VesselParams{}, layout, Footprint{});
  ThrusterHealth h;
  h.failed[1] = true;
  h.stuck[1] = 3.0;
  opt.setThrusterHealth(h);
  const auto dock = makeDockContext(loop::defaultDock(), false);
  const Thrusts prev{1.0, -2.0, 0.5, 0.0};
  opt.reset(prev);
  opt.optimize({5, -6, 0.2, 0, 0, 0}, prev, prev, dock, 3);
  for (int k = 0; k < opt.samples(); ++k) {
    for (int t = 0; t < opt.horizon(); ++t) ASSERT_EQ(opt.sampleCommand(k, t, 1), 3.0f) << k << " " << t;
  }
  for (int t = 0; t < opt.horizon(); ++t) EXPECT_EQ(opt.nominal(t, 1), 3.0f);
  EXPECT_EQ(opt.firstCommand()[1], 3.0);
  // The zero-thrust sample (k = 1) from rest: only the stuck port surge thruster pushes (X > 0,
  // and a yaw moment N = -y f < 0), whatever the actual thrust passed for it.
  const VesselState rest{0, 0, 0, 0, 0, 0};
  const auto poses = opt.rolloutSample(rest, {0.0, -6.0, 0.0, 0.0}, 1);
  EXPECT_GT(poses.back().x, 0.5);
  EXPECT_LT(poses.back().psi, -0.05);
  // Healthy again: the thruster follows the optimisation.
  opt.setThrusterHealth({});
  opt.optimize({5, -6, 0.2, 0, 0, 0}, prev, prev, dock, 4);
  bool varied = false;
  for (int k = 2; k < opt.samples() && !varied; ++k) varied = opt.sampleCommand(k, 5, 1) != 3.0f;
  EXPECT_TRUE(varied);
}

TEST(Controller, HoldAllocationLeavesAFailedThrusterAtItsStuckValue) {
  const auto cfg = robustConfig();
  Controller c(cfg, VesselParams{}, ThrusterLayout::vesselDefault());
  ThrusterHealth h;
  h.failed[3] = true;
  h.stuck[3] = 0.0;
  c.setThrusterHealth(h);
  // No dock estimate: search/hold allocates with the three others.
  const auto r = c.compute({0, 0, 0, 0.2, 0.1, 0.0}, {}, DockEstimate{}, 0);
  EXPECT_EQ(r.thrusts[3], 0.0);
  EXPECT_NE(r.thrusts[2], 0.0);
}

namespace {
loop::RealismResult runWithFailure(const VesselState& start, int thruster, double stuck, bool tell, double seconds) {
  loop::Realism re;
  re.failed = thruster;
  re.stuck = stuck;
  re.fail_time = 15.0;  // mid-approach (a front run docks at ~28 s)
  re.tell_controller = tell;
  return loop::runRealism(robustConfig(), start, loop::defaultDock(), seconds, re);
}
const VesselState kFrontStart{5.0, -6.0, 0.3, 0, 0, 0};
const VesselState kBehindStart{15.0, -5.0, M_PI, 0, 0, 0};
}  // namespace

// The port surge thruster jams at -3 N (astern) at 15 s. Told (the rollouts hold it there), MPPI
// re-allocates to the other three and docks; not told, the vessel hangs ~0.6 m off the berth.
TEST(ClosedLoop, ThreeThrustersDockWhenTheStuckOneIsHeldInTheRollouts) {
  const auto told = runWithFailure(kFrontStart, 1, -3.0, true, 80.0);
  EXPECT_FALSE(told.contact);
  EXPECT_TRUE(told.docked) << "error " << told.pos_err << " m";
  const auto untold = runWithFailure(kFrontStart, 1, -3.0, false, 80.0);
  EXPECT_FALSE(untold.contact);
  EXPECT_FALSE(untold.docked);
  EXPECT_GT(untold.pos_err, 0.2);
}

TEST(ClosedLoop, ThreeThrustersDockFromTheFrontWithOneStuckAtZero) {
  const auto r = runWithFailure(kFrontStart, 0, 0.0, true, 80.0);
  EXPECT_FALSE(r.contact);
  EXPECT_TRUE(r.docked) << "error " << r.pos_err << " m";
}

// From behind, losing the starboard surge thruster while going round the dock: the vessel does
// not reach the berth in 150 s, but it never touches a wall (it stops outside).
TEST(ClosedLoop, ThreeThrustersFromBehindNeverTouchAWall) {
  const auto r = runWithFailure(kBehindStart, 0, 0.0, true, 150.0);
  EXPECT_FALSE(r.contact);
}

// Moderate-like plant (model mismatch, 2x lag, 0.1 s + 0.1 s delays, 2 cm / 0.3 deg noise, bias,
// dead-band, gain errors, current, 0.5 N gusts): with the delays compensated, the state filtered
// and the fast observer fed forward the vessel docks; with the shipped defaults it does not.
TEST(ClosedLoop, DocksWithDelaysCompensatedUnderMismatchNoiseAndGusts) {
  loop::Realism re;
  re.seed = 3;
  re.mass_factor = 1.15, re.damping_factor = 0.85, re.lag_factor = 2.0;
  re.command_latency = re.odom_delay = 0.1;
  re.sigma_pos = 0.02, re.sigma_psi = 0.3 * M_PI / 180.0;
  re.bias_x = 0.015, re.bias_y = -0.01, re.bias_psi = 0.2 * M_PI / 180.0;
  re.force_x = 0.6, re.force_y = -0.4;
  re.deadband = 0.1;
  re.gain = {1.04, 0.97, 1.02, 0.96};
  re.dock_sigma_pos = 0.015, re.dock_sigma_psi = 0.1 * M_PI / 180.0;
  re.gust_sigma = 0.5;
  const auto cfg = robustConfig({"latency.odometry_delay=0.1", "latency.command_latency=0.1", "filter.enabled=true",
                                 "supervisor.observer_feedforward=true", "supervisor.observer_time_constant=0.15"});
  const auto r = loop::runRealism(cfg, kFrontStart, loop::defaultDock(), 90.0, re);
  EXPECT_FALSE(r.contact);
  EXPECT_TRUE(r.docked) << "error " << r.pos_err << " m, speed " << r.speed;
  const auto plain = loop::runRealism(robustConfig(), kFrontStart, loop::defaultDock(), 90.0, re);
  EXPECT_FALSE(plain.contact);
  EXPECT_FALSE(plain.docked);
}

// Waves as berth_sim's (three 0.5 N sinusoids around a 3 s period): the vessel reaches the berth
// either way, but only the wave predictor's feed-forward holds the 0.02 m/s speed tolerance.
TEST(ClosedLoop, WavesDockWithThePredictorAndNotWithout) {
  loop::Realism re;
  re.seed = 2;
  re.wave_amplitude = 0.5;
  const auto with = loop::runRealism(robustConfig({"waves.enabled=true"}), kFrontStart, loop::defaultDock(), 60.0, re);
  EXPECT_FALSE(with.contact);
  EXPECT_TRUE(with.docked) << "error " << with.pos_err << " m, speed " << with.speed;
  EXPECT_LT(with.pos_err, 0.01);
  const auto without = loop::runRealism(robustConfig(), kFrontStart, loop::defaultDock(), 60.0, re);
  EXPECT_FALSE(without.contact);
  EXPECT_FALSE(without.docked);
  EXPECT_LT(without.pos_err, 0.1);  // at the berth, swaying
}

TEST(StateFilter, AveragesWhiteNoiseWithoutLagAndRejectsAJump) {
  StateFilterSettings s;
  s.enabled = true;
  StateFilter f(s);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.02);
  double se_raw = 0.0, se_f = 0.0;
  const int steps = 600;
  for (int k = 0; k < steps; ++k) {  // moving at 0.1 m/s along x at heading 0
    const double t = 0.1 * k;
    const VesselState truth{0.1 * t, 1.0, 0.0, 0.1, 0.0, 0.0};
    VesselState m = truth;
    m.x += n(rng), m.y += n(rng);
    const VesselState e = f.update(m, k == 0 ? 0.0 : 0.1);
    if (k > 100) {
      se_raw += std::pow(m.x - truth.x, 2) + std::pow(m.y - truth.y, 2);
      se_f += std::pow(e.x - truth.x, 2) + std::pow(e.y - truth.y, 2);
    }
  }
  EXPECT_LT(std::sqrt(se_f / se_raw), 0.3);  // ~ sqrt(dt / 2 tau) = 0.16
  // A 0.5 m multipath jump for 2 s is not followed; a persistent offset is, after the timeout.
  const VesselState at{6.0, 1.0, 0.0, 0.0, 0.0, 0.0};
  for (int k = 0; k < 20; ++k) EXPECT_NEAR(f.update({6.5, 1.0, 0.0, 0, 0, 0}, 0.1).x, at.x, 0.05);
  for (int k = 0; k < 20; ++k) f.update(at, 0.1);
  VesselState e{};
  for (int k = 0; k < 40; ++k) e = f.update({6.5, 1.0, 0.0, 0, 0, 0}, 0.1);
  EXPECT_NEAR(e.x, 6.5, 1e-9);
}

TEST(Optimizer, AddToNominalShiftsEveryStepButNotAStuckThruster) {
  auto cfg = robustConfig({"mppi.samples=64", "mppi.horizon=10"});
  Optimizer opt(cfg.optimizer, cfg.critics, VesselParams{}, ThrusterLayout::vesselDefault(), Footprint{});
  opt.reset({1.0, 1.0, 1.0, 5.5});
  ThrusterHealth h;
  h.failed[0] = true;
  h.stuck[0] = 2.0;
  opt.setThrusterHealth(h);
  opt.addToNominal({0.5, -0.25, 0.1, 1.0});
  for (int t = 0; t < opt.horizon(); ++t) {
    EXPECT_FLOAT_EQ(opt.nominal(t, 0), 2.0f);
    EXPECT_FLOAT_EQ(opt.nominal(t, 1), 0.75f);
    EXPECT_FLOAT_EQ(opt.nominal(t, 2), 1.1f);
    EXPECT_FLOAT_EQ(opt.nominal(t, 3), 6.0f);  // clamped at the limit
  }
}
