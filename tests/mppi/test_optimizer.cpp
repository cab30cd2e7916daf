#include "closed_loop.hpp"

#include "berth/mppi/optimizer.hpp"

#include <gtest/gtest.h>

using namespace berth;
using namespace berth::mppi;

namespace {
ControllerConfig berthConfig(const std::vector<std::string>& o = {}) {
  return loop::loadConfig(defaultConfigFile(Profile::kBerth), o);
}
}  // namespace

TEST(Weights, SumToOneAndPickTheCheapestAsLambdaVanishes) {
  Eigen::ArrayXf costs(6);
  costs << 5.0f, 3.0f, 7.5f, 2.5f, 100.0f, 2.6f;
  Eigen::ArrayXf w;
  for (double lambda : {100.0, 1.0, 0.1}) {
    Optimizer::computeWeights(costs, lambda, w);
    EXPECT_NEAR(w.sum(), 1.0f, 1e-5f);
    EXPECT_TRUE((w >= 0.0f).all());
  }
  Optimizer::computeWeights(costs, 1e-4, w);
  EXPECT_NEAR(w[3], 1.0f, 1e-6f);
  EXPECT_NEAR(w.sum(), 1.0f, 1e-6f);
  // Large lambda: nearly uniform, ESS -> 1.
  const double ess = Optimizer::computeWeights(costs, 1e6, w);
  EXPECT_NEAR(ess, 1.0, 1e-3);
  // Weights are ordered like the costs (cheaper is heavier).
  Optimizer::computeWeights(costs, 1.0, w);
  EXPECT_GT(w[3], w[5]);
  EXPECT_GT(w[5], w[1]);
  EXPECT_GT(w[1], w[0]);
}

TEST(Optimizer, EverySampleRespectsThrustAndRateLimits) {
  auto cfg = berthConfig({"mppi.samples=512", "mppi.horizon=40", "mppi.thrust_rate_limit=20.0",
                          "mppi.noise_std=[5.0, 5.0, 5.0, 5.0]"});
  auto layout = ThrusterLayout::paperDefault();
  Optimizer opt(cfg.optimizer, cfg.critics, VesselParams{}, layout, Footprint{});
  const auto dock = makeDockContext(loop::defaultDock(), false);
  const Thrusts prev{5.5, -5.5, 0.0, 3.0};
  opt.reset(prev);
  opt.optimize({5, -6, 0.2, 0, 0, 0}, prev, prev, dock, 7);
  const float step = 20.0f * 0.1f;
  int at_limit = 0;
  for (int k = 0; k < opt.samples(); ++k) {
    for (int j = 0; j < 4; ++j) {
      float last = float(prev[j]);
      for (int t = 0; t < opt.horizon(); ++t) {
        const float u = opt.sampleCommand(k, t, j);
        ASSERT_GE(u, -6.0f);
        ASSERT_LE(u, 6.0f);
        ASSERT_LE(std::abs(u - last), step + 1e-5f) << "sample " << k << " step " << t << " thruster " << j;
        at_limit += std::abs(u) > 5.999f;
        last = u;
      }
    }
  }
  EXPECT_GT(at_limit, 0);  // the noise is large enough that the clamp matters
  // The updated nominal respects them too.
  for (int j = 0; j < 4; ++j) {
    float last = float(prev[j]);
    for (int t = 0; t < opt.horizon(); ++t) {
      EXPECT_LE(std::abs(opt.nominal(t, j)), 6.0f);
      EXPECT_LE(std::abs(opt.nominal(t, j) - last), step + 1e-5f);
      last = opt.nominal(t, j);
    }
  }
}

TEST(Optimizer, KeptSamplesAreTheNominalAndZero) {
  auto cfg = berthConfig({"mppi.samples=64", "mppi.horizon=10", "mppi.thrust_rate_limit=0.0", "mppi.smoothing.enabled=false"});
  Optimizer opt(cfg.optimizer, cfg.critics, VesselParams{}, ThrusterLayout::paperDefault(), Footprint{});
  const Thrusts fill{1.0, 2.0, -1.0, 0.5};
  opt.reset(fill);
  opt.optimize({5, -6, 0, 0, 0, 0}, fill, fill, makeDockContext(loop::defaultDock(), false), 1);
  for (int t = 0; t < 10; ++t) {
    for (int j = 0; j < 4; ++j) {
      EXPECT_FLOAT_EQ(opt.sampleCommand(0, t, j), float(fill[j]));
      EXPECT_FLOAT_EQ(opt.sampleCommand(1, t, j), 0.0f);
    }
  }
}

TEST(Optimizer, NominalIsTheWeightedMeanOfTheSamples) {
  // 300 samples: 19 packets, so the last block of the weighted mean is a partial one.
  for (int threads : {1, 2}) {
    auto cfg = berthConfig({"mppi.samples=300", "mppi.horizon=24", "mppi.thrust_rate_limit=0.0",
                            "mppi.smoothing.enabled=false", "mppi.threads=" + std::to_string(threads)});
    Optimizer opt(cfg.optimizer, cfg.critics, VesselParams{}, ThrusterLayout::paperDefault(), Footprint{});
    const Thrusts fill{1.0, 2.0, -1.0, 0.5};
    opt.reset(fill);
    opt.optimize({5, -6, 0.2, 0.3, 0, 0}, fill, fill, makeDockContext(loop::defaultDock(), false), 3);
    ASSERT_EQ(opt.samples(), 304);
    const Eigen::ArrayXf& w = opt.weights();
    ASSERT_NEAR(w.sum(), 1.0f, 1e-5f);
    double spread = 0.0;
    for (int t = 0; t < opt.horizon(); ++t) {
      for (int j = 0; j < 4; ++j) {
        double mean = 0.0;
        for (int k = 0; k < opt.samples(); ++k) mean += double(w[k]) * opt.sampleCommand(k, t, j);
        EXPECT_NEAR(opt.nominal(t, j), mean, 1e-4) << "threads " << threads << " step " << t << " thruster " << j;
        spread += std::abs(opt.sampleCommand(303, t, j) - opt.sampleCommand(2, t, j));
      }
    }
    EXPECT_GT(spread, 1.0);  // the samples differ, so the mean is not trivially the fill
  }
}

TEST(Optimizer, OneAndTwoThreadsGiveIdenticalCommands) {
  const auto dock = loop::defaultDock();
  // 2048 samples fill whole blocks of the weighted mean; 300 end in a partial one.
  for (const char* samples : {"mppi.samples=2048", "mppi.samples=300"}) {
    SCOPED_TRACE(samples);
    std::vector<Thrusts> out[2];
    for (int th = 1; th <= 2; ++th) {
      Controller c(berthConfig({"mppi.threads=" + std::to_string(th), "mppi.iterations=2", samples}),
                   VesselParams{}, ThrusterLayout::paperDefault());
      VesselState s{5.0, -6.0, 0.3, 0.1, 0.0, 0.0};
      Thrusts actual{};
      for (int cyc = 0; cyc < 15; ++cyc) {
        const auto r = c.compute(s, actual, dock, std::uint64_t(cyc));
        out[th - 1].push_back(r.thrusts);
        actual = r.thrusts;
        s.x += 0.02;  // a moving state so every cycle differs
      }
    }
    for (std::size_t i = 0; i < out[0].size(); ++i) {
      for (int j = 0; j < 4; ++j) EXPECT_EQ(out[0][i][j], out[1][i][j]) << "cycle " << i << " thruster " << j;
    }
  }
}

TEST(Optimizer, SameCycleSameResultOtherCycleOtherNoise) {
  const auto dock = loop::defaultDock();
  auto run = [&](std::uint64_t cycle) {
    Controller c(berthConfig(), VesselParams{}, ThrusterLayout::paperDefault());
    return c.compute({5.0, -6.0, 0.3, 0, 0, 0}, {}, dock, cycle).thrusts;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

TEST(Controller, WithoutAnEstimateHoldsAndSearches) {
  Controller c(berthConfig(), VesselParams{}, ThrusterLayout::paperDefault());
  DockEstimate none;
  const VesselParams vp;
  auto layout = ThrusterLayout::paperDefault();
  VesselState s{0, 0, 0, 0.3, 0.2, 0};
  Thrusts actual{};
  for (int i = 0; i < 600; ++i) {  // 60 s
    const auto r = c.compute(s, actual, none, std::uint64_t(i));
    ASSERT_EQ(r.mode, ControlMode::kSearch);
    for (int k = 0; k < 10; ++k) {
      layout.updateActual(actual, r.thrusts, 0.01);
      vesselStepRk4(vp, s, layout.toBodyForce(actual), 0.01);
    }
  }
  EXPECT_LT(std::hypot(s.u, s.v), 0.01);
  EXPECT_NEAR(s.r, c.config().supervisor.search_yaw_rate, 0.01);
  EXPECT_LT(std::hypot(s.x, s.y), 1.0);  // stopped near where it lost the dock
}

TEST(Controller, IgnoresAStaleEstimate) {
  Controller c(berthConfig(), VesselParams{}, ThrusterLayout::paperDefault());
  auto dock = loop::defaultDock();
  dock.age = c.config().supervisor.max_estimate_age + 1.0;  // older than the limit
  const auto r = c.compute({0, 0, 0, 0, 0, 0}, {}, dock, 0);
  EXPECT_EQ(r.mode, ControlMode::kSearch);
  // Zero velocity and a search yaw rate: translation thrusts cancel, only a yaw moment.
  const auto tau = ThrusterLayout::paperDefault().toBodyForce(r.thrusts);
  EXPECT_NEAR(tau.X, 0.0, 1e-9);
  EXPECT_NEAR(tau.Y, 0.0, 1e-9);
  EXPECT_GT(tau.N, 0.0);
  dock.age = 0.1;
  EXPECT_EQ(c.compute({0, 0, 0, 0, 0, 0}, {}, dock, 1).mode, ControlMode::kDocking);
}

// After an emergency stop (berth_mppi does not run the controller while /estop is engaged and the
// thrusters are stopped): resume() keeps the entrance latch but starts from the actual thrust, not
// from the command before the stop; reset() forgets the latch.
TEST(Controller, ResumeAfterAStopKeepsTheLatchAndStartsFromTheActualThrust) {
  Controller c(berthConfig(), VesselParams{}, ThrusterLayout::paperDefault());
  const auto dock = loop::defaultDock();
  // At the entry, aligned: latched. Then drifting out fast: the controller pushes hard.
  ControlResult r = c.compute({8.0, -5.0, 0.0, 0.0, 0.0, 0.0}, {}, dock, 0);
  ASSERT_TRUE(c.entranceLatched());
  Thrusts actual{};
  for (std::uint64_t k = 1; k <= 20; ++k) {
    r = c.compute({7.8, -5.0, 0.0, -0.5, 0.0, 0.0}, actual, dock, k);
    actual = r.thrusts;
  }
  const double step = c.config().optimizer.thrust_rate_limit * c.config().optimizer.dt;
  double largest = 0.0;
  for (double f : r.thrusts) largest = std::max(largest, std::abs(f));
  ASSERT_GT(largest, step + 0.5) << "the command before the stop must be far from zero for this test to bite";

  c.resume();  // the stop is released 10 s later; the thrusters were at zero meanwhile
  EXPECT_TRUE(c.entranceLatched());
  r = c.compute({7.8, -5.0, 0.0, 0.0, 0.0, 0.0}, Thrusts{}, dock, 120);
  EXPECT_EQ(r.mode, ControlMode::kDocking);
  for (double f : r.thrusts) EXPECT_LE(std::abs(f), step + 1e-9);  // rate-limited from zero, not from before
  c.reset();
  EXPECT_FALSE(c.entranceLatched());
}

TEST(Controller, ReturnsTrajectoriesForVisualisation) {
  Controller c(berthConfig(), VesselParams{}, ThrusterLayout::paperDefault());
  const auto r = c.compute({5.0, -6.0, 0.3, 0, 0, 0}, {}, loop::defaultDock(), 0);
  EXPECT_EQ(int(r.optimal_trajectory.size()), c.config().optimizer.horizon);
  EXPECT_EQ(int(r.samples.size()), c.config().optimizer.visualization_samples);
  EXPECT_GT(r.ess_fraction, 0.0);
  EXPECT_GT(r.compute_ms, 0.0);
}

TEST(ClosedLoop, PointToPointInOpenWaterConvergesAndStops) {
  DockEstimate goal;
  goal.valid = true;
  goal.dock = {4.0, 3.0, 1.0};
  goal.entry = goal.dock.position();  // no walls: straight to the goal
  const auto r = loop::runClosedLoop(berthConfig({"mppi.samples=1024"}), {0, 0, 0, 0, 0, 0}, goal, 60.0, 10.0);
  EXPECT_LT(r.max_pos_err_hold, 0.05);
  EXPECT_LT(r.max_head_err_hold_deg, 1.0);
  EXPECT_LT(r.max_speed_hold, 0.01);
  EXPECT_FALSE(r.contact);
}
