// Simulator realism (berth/sim/realism.hpp): each error model's statistics with fixed seeds, the
// presets and their per-key overrides, and that preset none leaves the simulator bit-identical.
#include "berth/core/parameters.hpp"
#include "berth/sim/actuators.hpp"
#include "berth/sim/lidar_realism.hpp"
#include "berth/sim/nav_errors.hpp"
#include "berth/sim/realism.hpp"
#include "berth/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace bs = berth::sim;
using berth::Pose2;
using berth::Thrusts;
using berth::VesselState;

namespace {

constexpr double kPi = std::numbers::pi;

// Runs the model over ticks of dt for `duration` and returns the x bias at each tick.
std::vector<double> biasSeries(const bs::NavErrorSpec& spec, std::uint64_t seed, double dt, double duration) {
  bs::NavErrorModel m(spec);
  m.reset(seed);
  std::vector<double> out;
  const int n = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k <= n; ++k) {
    m.tick(k * dt, VesselState{});
    out.push_back(m.biasX());
  }
  return out;
}

// 4-sigma binomial band for n trials of probability p.
void expectBinomial(long hits, long n, double p, const std::string& what) {
  const double mean = n * p, sd = std::sqrt(n * p * (1.0 - p));
  EXPECT_NEAR(static_cast<double>(hits), mean, 4.0 * sd + 1.0) << what << ": " << hits << " of " << n;
}

bs::LidarSpec quietLidar(int rays) {
  bs::LidarSpec s;
  s.num_rays = rays;
  s.angle_increment = 2.0 * kPi / rays;
  s.noise_sigma = 0.0;
  return s;
}

}  // namespace

TEST(NavErrors, GaussMarkovBiasIsStationaryWithItsCorrelationTime) {
  bs::NavErrorSpec spec;
  spec.bias_position_sigma = 0.05;
  spec.bias_time_constant = 20.0;
  double var0 = 0.0, varT = 0.0, cov = 0.0;
  const int seeds = 400;
  const int lag = 20 * 50;  // tau at 50 Hz
  for (int s = 1; s <= seeds; ++s) {
    const auto b = biasSeries(spec, s, 0.02, 20.0);
    var0 += b.front() * b.front();
    varT += b[lag] * b[lag];
    cov += b.front() * b[lag];
  }
  var0 /= seeds;
  varT /= seeds;
  cov /= seeds;
  EXPECT_NEAR(std::sqrt(var0), 0.05, 0.006);  // stationary from the start
  EXPECT_NEAR(std::sqrt(varT), 0.05, 0.006);
  EXPECT_NEAR(cov / var0, std::exp(-1.0), 0.1);  // correlation at lag tau
}

TEST(NavErrors, RandomWalkBiasVarianceGrowsLinearly) {
  bs::NavErrorSpec spec;
  spec.bias_position_sigma = 0.01;  // m / sqrt(s)
  spec.bias_time_constant = 0.0;
  double v10 = 0.0, v40 = 0.0;
  const int seeds = 400;
  for (int s = 1; s <= seeds; ++s) {
    const auto b = biasSeries(spec, s, 0.02, 40.0);
    EXPECT_EQ(b.front(), 0.0);
    v10 += b[500] * b[500];
    v40 += b[2000] * b[2000];
  }
  v10 /= seeds;
  v40 /= seeds;
  EXPECT_NEAR(v10, 0.01 * 0.01 * 10.0, 0.25 * 0.001);
  EXPECT_NEAR(v40, 0.01 * 0.01 * 40.0, 0.25 * 0.004);
}

TEST(NavErrors, AStepArrivesExactlyAfterTheDelay) {
  bs::NavErrorSpec spec;
  spec.delay = 0.1;
  bs::NavErrorModel m(spec);
  m.reset(3);
  std::vector<bs::NavSample> got;
  for (int k = 0; k <= 50; ++k) {
    const double t = k * 0.02;
    VesselState s{};
    s.x = t >= 0.5 - 1e-9 ? 1.0 : 0.0;  // the truth steps at t = 0.5
    m.tick(t, s);
    bs::NavSample n;
    while (m.pop(t, n)) {
      EXPECT_NEAR(t - n.stamp, 0.1, 1e-9) << "delivered at " << t;
      if (n.state.x == 1.0 && got.empty()) EXPECT_NEAR(t, 0.6, 1e-9);
      if (n.state.x == 1.0) got.push_back(n);
    }
  }
  ASSERT_FALSE(got.empty());
  EXPECT_NEAR(got.front().stamp, 0.5, 1e-9);
}

TEST(NavErrors, OutputRateDecimatesTheTicks) {
  bs::NavErrorSpec spec;
  spec.rate_hz = 10.0;
  bs::NavErrorModel m(spec);
  m.reset(1);
  int samples = 0;
  for (int k = 0; k < 500; ++k) {  // 10 s at 50 Hz
    const double t = k * 0.02;
    m.tick(t, VesselState{});
    bs::NavSample n;
    while (m.pop(t, n)) {
      ++samples;
      EXPECT_NEAR(std::remainder(n.stamp, 0.1), 0.0, 1e-9) << n.stamp;
    }
  }
  EXPECT_EQ(samples, 100);
}

TEST(NavErrors, JumpsFollowTheirRate) {
  bs::NavErrorSpec spec;
  spec.jump_rate = 0.05;
  spec.jump_magnitude = 0.5;
  spec.jump_duration = 1.0;
  bs::NavErrorModel m(spec);
  m.reset(11);
  const double duration = 20000.0, dt = 0.1;
  double on_time = 0.0;
  for (int k = 0; k * dt < duration; ++k) {
    m.tick(k * dt, VesselState{});
    const double j = std::hypot(m.jumpX(), m.jumpY());
    if (j > 0.0) {
      EXPECT_NEAR(j, 0.5, 1e-12);
      on_time += dt;
    }
  }
  // Jumps start only while none is on: rate over the time off.
  const double expected = spec.jump_rate * (duration - on_time);
  EXPECT_NEAR(static_cast<double>(m.jumpsStarted()), expected, 4.0 * std::sqrt(expected));
  EXPECT_NEAR(on_time, m.jumpsStarted() * 1.0, 0.05 * m.jumpsStarted() + 1.0);
}

TEST(LidarRealism, DropoutRateIsWithinBinomialBoundsAndLeavesTheNoiseStream) {
  const bs::World world = bs::World::paper();
  bs::LidarSpec spec = quietLidar(3600);
  spec.noise_sigma = 0.05;
  bs::LidarErrorSpec errors;
  bs::PoseHistory h(2);
  h.push(0.0, {8.0, -5.0, 0.0});
  bs::LidarRealism clean(spec, {}), dropped(spec, [] {
    bs::LidarErrorSpec e;
    e.dropout_probability = 0.02;
    return e;
  }());
  clean.reset(5);
  dropped.reset(5);
  long hits = 0, lost = 0;
  for (int scan = 0; scan < 20; ++scan) {
    std::vector<float> a, b;
    berth::Rng ra(scan, berth::rng_stream::kLidar), rb(scan, berth::rng_stream::kLidar);
    clean.scan(world, h, 0.0, ra, a);
    dropped.scan(world, h, 0.0, rb, b);
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!std::isfinite(a[i])) continue;
      ++hits;
      if (!std::isfinite(b[i])) ++lost;
      else EXPECT_EQ(a[i], b[i]);  // the noise draws are the same with dropouts on
    }
  }
  ASSERT_GT(hits, 10000);
  expectBinomial(lost, hits, 0.02, "dropouts");
}

TEST(LidarRealism, SprayReturnsAreNearAndAtTheirRate) {
  const bs::World world;  // no walls: every return is spray
  bs::LidarSpec spec = quietLidar(3600);
  bs::LidarErrorSpec e;
  e.spray_probability = 0.01;
  e.spray_max_range = 2.0;
  bs::LidarRealism l(spec, e);
  l.reset(9);
  bs::PoseHistory h(2);
  h.push(0.0, {});
  long spray = 0, rays = 0;
  berth::Rng rng(1, berth::rng_stream::kLidar);
  for (int scan = 0; scan < 20; ++scan) {
    std::vector<float> r;
    l.scan(world, h, 0.0, rng, r);
    for (float v : r) {
      ++rays;
      if (std::isfinite(v)) {
        ++spray;
        EXPECT_GE(v, spec.range_min);
        EXPECT_LE(v, 2.0);
      } else {
        EXPECT_GT(v, 0.0f);  // +inf, REP 117
      }
    }
  }
  expectBinomial(spray, rays, 0.01, "spray");
  EXPECT_EQ(l.sprayReturns(), spray);
}

TEST(LidarRealism, MountErrorMovesAndTurnsTheRays) {
  bs::World world;
  world.walls.push_back({5.0, 0.0, kPi / 2, 20.0, 0.2});  // a wall across x = 5 (face at 4.9)
  const bs::LidarSpec spec = quietLidar(360);  // ray 180 points forward (angle 0)
  bs::PoseHistory h(2);
  h.push(0.0, {});
  berth::Rng rng;
  std::vector<float> r;
  bs::LidarErrorSpec e;
  e.mount_error = {0.5, 0.0, 0.0};
  bs::LidarRealism shifted(spec, e);
  shifted.scan(world, h, 0.0, rng, r);
  EXPECT_NEAR(r[180], 4.4, 1e-5);
  e.mount_error = {0.0, 0.0, berth::degToRad(10.0)};
  bs::LidarRealism turned(spec, e);
  turned.scan(world, h, 0.0, rng, r);
  EXPECT_NEAR(r[180], 4.9 / std::cos(berth::degToRad(10.0)), 1e-4);
  // Ray 170 (-10 deg in the LiDAR frame) now points straight ahead.
  EXPECT_NEAR(r[170], 4.9, 1e-4);
}

TEST(LidarRealism, MotionDistortionTakesEachRayAtItsOwnTime) {
  bs::World world;  // a closed 10 m x 10 m box: every ray hits
  world.walls.push_back({5.0, 0.0, kPi / 2, 10.2, 0.2});
  world.walls.push_back({-5.0, 0.0, kPi / 2, 10.2, 0.2});
  world.walls.push_back({0.0, 5.0, 0.0, 10.2, 0.2});
  world.walls.push_back({0.0, -5.0, 0.0, 10.2, 0.2});
  bs::LidarSpec spec = quietLidar(360);
  spec.rate_hz = 10.0;
  bs::LidarErrorSpec e;
  e.motion_distortion = true;
  e.latency = 0.1;
  bs::LidarRealism l(spec, e);
  EXPECT_NEAR(l.timeIncrement(), 0.1 / 360.0, 1e-15);
  // A vessel turning at 1 rad/s: over the sweep it turns 0.1 rad.
  bs::PoseHistory h(200);
  for (int k = 0; k <= 100; ++k) h.push(k * 0.01, {1.0, 0.5, 1.0 * k * 0.01});
  std::vector<float> distorted;
  berth::Rng rng;
  l.scan(world, h, 0.0, rng, distorted);
  bs::LidarRealism instant(spec, {});
  int differ = 0;
  for (int i : {0, 90, 180, 270, 359}) {
    const double ti = i * l.timeIncrement();
    bs::PoseHistory at(2);
    at.push(0.0, h.at(ti));
    std::vector<float> ref;
    instant.scan(world, at, 0.0, rng, ref);
    EXPECT_NEAR(distorted[static_cast<std::size_t>(i)], ref[static_cast<std::size_t>(i)], 1e-5) << "ray " << i;
  }
  std::vector<float> at0;
  instant.scan(world, h, 0.0, rng, at0);
  for (std::size_t i = 0; i < at0.size(); ++i) differ += std::abs(at0[i] - distorted[i]) > 1e-3 ? 1 : 0;
  EXPECT_GT(differ, 50);  // the skew is visible: late rays differ from an instantaneous scan
  EXPECT_NEAR(h.at(0.05).psi, 0.05, 1e-12);
}

TEST(Actuators, DeadbandGainLagAndLatency) {
  berth::ThrusterLayout layout = berth::ThrusterLayout::vesselDefault();  // 0.05 s lag
  bs::ActuatorSpec spec;
  spec.deadband = 0.5;
  spec.gain_error = 0.2;
  spec.lag_factor = 2.0;
  spec.latency = 0.1;
  bs::ActuatorModel a(layout, spec, 0.01);
  berth::Rng mm(7, berth::rng_stream::kPlantMismatch);
  a.reset(7, mm);
  for (double g : a.gains()) {
    EXPECT_GE(g, 0.8);
    EXPECT_LE(g, 1.2);
  }
  EXPECT_NEAR(a.plantThrusters().thrusters[0].time_constant, 0.1, 1e-12);
  Thrusts actual{};
  const Thrusts cmd{0.4, 2.0, 2.0, 2.0};  // thruster 0 inside the dead-band
  int first_move = -1, k = 0;
  for (; k < 300; ++k) {
    a.step(k * 0.01, cmd, actual);
    if (first_move < 0 && actual[1] != 0.0) first_move = k;
    if (first_move >= 0 && k == first_move + 9) EXPECT_NEAR(actual[1], 2.0 * a.gains()[1] * (1.0 - std::exp(-1.0)), 0.01);
  }
  EXPECT_EQ(first_move, 10);  // 0.1 s latency = 10 physics steps
  EXPECT_EQ(actual[0], 0.0);
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(actual[static_cast<std::size_t>(i)], 2.0 * a.gains()[static_cast<std::size_t>(i)], 1e-6);
}

TEST(Actuators, AThrusterFailsAtItsTimeStuckAtZeroOrStuck) {
  const berth::ThrusterLayout layout = berth::ThrusterLayout::vesselDefault();
  for (bs::FailureMode mode : {bs::FailureMode::zero, bs::FailureMode::stuck}) {
    bs::ActuatorSpec spec;
    spec.failure = {mode, 1.0, 2, 1.0, 0.0, 0.0};
    bs::ActuatorModel a(layout, spec, 0.01);
    berth::Rng mm(1, berth::rng_stream::kPlantMismatch);
    a.reset(1, mm);
    Thrusts actual{};
    for (int k = 0; k < 300; ++k) {
      const double t = k * 0.01;
      a.step(t, {3.0, 3.0, t < 1.5 ? 3.0 : -3.0, 3.0}, actual);
      if (t < 1.0 - 1e-9) EXPECT_EQ(a.fault(2), bs::ThrusterFault::none);
    }
    EXPECT_NEAR(a.faultTime(2), 1.0, 1e-9);
    if (mode == bs::FailureMode::zero) {
      EXPECT_EQ(a.fault(2), bs::ThrusterFault::stuck_zero);
      EXPECT_EQ(actual[2], 0.0);
    } else {
      EXPECT_EQ(a.fault(2), bs::ThrusterFault::stuck_value);
      EXPECT_NEAR(actual[2], 3.0, 1e-3);  // jammed at what it delivered at t = 1, despite -3 N
    }
    EXPECT_NEAR(actual[0], 3.0, 1e-6);
    EXPECT_EQ(a.fault(0), bs::ThrusterFault::none);
  }
}

TEST(Actuators, DrawnFailuresHitAboutTheirProbabilityInTheirWindow) {
  bs::ActuatorSpec spec;
  spec.failure = {bs::FailureMode::random, 0.2, -1, -1.0, 10.0, 30.0};
  bs::ActuatorModel a(berth::ThrusterLayout::vesselDefault(), spec, 0.01);
  long fails = 0;
  const long n = 2000;
  for (long s = 0; s < n; ++s) {
    berth::Rng mm(s, berth::rng_stream::kPlantMismatch);
    a.reset(static_cast<std::uint64_t>(s), mm);
    const auto& f = a.plannedFailure();
    if (!f.fails) continue;
    ++fails;
    EXPECT_GE(f.time, 10.0);
    EXPECT_LE(f.time, 30.0);
    EXPECT_GE(f.thruster, 0);
    EXPECT_LE(f.thruster, 3);
  }
  expectBinomial(fails, n, 0.2, "failures");
}

TEST(Mismatch, FactorsStayWithinTheirBounds) {
  bs::MismatchSpec spec{0.2, 0.1, 0.35, 0.0};
  const berth::VesselParams nominal;
  double lo = 2.0, hi = 0.0;
  for (std::uint64_t s = 0; s < 2000; ++s) {
    berth::Rng rng(s, berth::rng_stream::kPlantMismatch);
    const berth::VesselParams p = bs::drawPlant(nominal, spec, rng);
    for (double f : {p.m11 / nominal.m11, p.m22 / nominal.m22}) {
      EXPECT_GE(f, 0.8);
      EXPECT_LE(f, 1.2);
      lo = std::min(lo, f);
      hi = std::max(hi, f);
    }
    EXPECT_GE(p.m33 / nominal.m33, 0.9);
    EXPECT_LE(p.m33 / nominal.m33, 1.1);
    EXPECT_GE(p.d22 / nominal.d22, 0.65);
    EXPECT_LE(p.d22 / nominal.d22, 1.35);
  }
  EXPECT_LT(lo, 0.81);  // the draws cover the range
  EXPECT_GT(hi, 1.19);
}

TEST(RealismParameters, PresetsLoadAndEachKeyOverrides) {
  berth::params::Parameters p("berth_sim");
  p.setOverride("realism.preset=moderate");
  p.setOverride("realism.nav.delay=0.3");
  p.setOverride("realism.lidar.latency=0.3");
  p.setOverride("odometry.position_sigma=0.07");
  const bs::SimulatorConfig c = bs::simulatorConfigFromParameters(p);
  p.finalize();
  EXPECT_EQ(c.realism.preset, "moderate");
  EXPECT_DOUBLE_EQ(c.realism.nav.delay, 0.3);  // overridden
  EXPECT_DOUBLE_EQ(c.realism.mismatch.mass, 0.2);  // the preset's
  EXPECT_DOUBLE_EQ(c.realism.lidar.dropout_probability, 0.02);
  EXPECT_NEAR(c.realism.lidar.mount_error.psi, berth::degToRad(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(c.odometry_noise.position, 0.07);
  EXPECT_NEAR(c.odometry_noise.heading, berth::degToRad(0.3), 1e-12);
  EXPECT_EQ(c.lidar.num_rays, 541);  // hokuyo_ust20
  EXPECT_NEAR(c.lidar.range_max, 20.0, 1e-12);

  berth::params::Parameters h("berth_sim");
  h.setOverride("realism.preset=harsh");
  const bs::SimulatorConfig ch = bs::simulatorConfigFromParameters(h);
  EXPECT_EQ(ch.lidar.num_rays, 360);  // rplidar_a2
  EXPECT_EQ(ch.realism.actuators.failure.mode, bs::FailureMode::random);
  EXPECT_DOUBLE_EQ(ch.realism.actuators.failure.probability, 0.2);
  EXPECT_DOUBLE_EQ(ch.realism.mismatch.linear_damping, 0.35);
}

TEST(RealismParameters, BadValuesNameTheirKey) {
  auto error = [](const std::string& assignment) {
    berth::params::Parameters p("berth_sim");
    p.setOverride(assignment);
    try {
      bs::simulatorConfigFromParameters(p);
    } catch (const berth::params::ParameterError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("realism.preset=extreme").find("realism.preset"), std::string::npos);
  EXPECT_NE(error("realism.mismatch.mass=1.5").find("realism.mismatch.mass"), std::string::npos);
  EXPECT_NE(error("realism.thrusters.failure.mode=explode").find("realism.thrusters.failure.mode"), std::string::npos);
  EXPECT_NE(error("lidar.model=velodyne").find("lidar.model"), std::string::npos);
  EXPECT_NE(error("realism.lidar.motion_distortion=true").find("realism.lidar.latency"), std::string::npos);
}

TEST(RealismNone, LeavesTheSimulatorBitIdentical) {
  berth::params::Parameters p("berth_sim");
  p.setOverride("realism.preset=none");
  const bs::SimulatorConfig from_params = bs::simulatorConfigFromParameters(p);
  EXPECT_FALSE(from_params.realism.active());
  EXPECT_FALSE(bs::realismPreset("none").active());
  EXPECT_TRUE(bs::realismPreset("moderate").active());
  bs::SimulatorConfig plain;
  plain.disturbance.kind = bs::DisturbanceSpec::Kind::current_wind;
  bs::SimulatorConfig with_none = plain;
  with_none.realism = bs::realismPreset("none");
  bs::Simulator a(plain), b(with_none), c(plain);
  a.reset({5.0, -5.0, 0.1}, 3);
  b.reset({5.0, -5.0, 0.1}, 3);
  c.reset({5.0, -5.0, 0.1}, 3);
  std::string csv_a, csv_b;
  std::vector<float> sa, sb;
  std::vector<bs::NavSample> due;
  for (int k = 0; k < 200; ++k) {
    const Thrusts f{2.0 + std::sin(0.1 * k), 2.0, 0.5, -0.5};
    a.advance(0.1, f);
    b.advance(0.1, f);
    c.advance(0.1, f);
    a.appendTrajectoryCsvRow(csv_a);
    b.appendTrajectoryCsvRow(csv_b);
    a.scan(sa);
    b.scan(sb);
    ASSERT_EQ(sa, sb);
    const VesselState oa = a.odometry();
    due.clear();
    b.odometryTick(due);
    ASSERT_EQ(due.size(), 1u);
    EXPECT_EQ(due[0].stamp, b.time());
    EXPECT_EQ(oa.x, due[0].state.x);
    EXPECT_EQ(oa.psi, due[0].state.psi);
    EXPECT_EQ(b.plant().m11, plain.vessel.m11);
  }
  EXPECT_EQ(csv_a, csv_b);
}
