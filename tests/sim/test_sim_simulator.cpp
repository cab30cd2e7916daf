// The assembled Simulator: physics against the analytic steady state, determinism of the CSV,
// disturbances, episode wiring and the parameter reading.
#include "berth/core/parameters.hpp"
#include "berth/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <numbers>

// Counts heap allocations so the per-step path can be checked allocation-free.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace berth;
using namespace berth;
using namespace berth::sim;

namespace {
SimulatorConfig noisyConfig(std::uint64_t seed) {
  SimulatorConfig c;
  c.seed = seed;
  c.lidar.num_rays = 360;
  c.lidar.angle_increment = 2 * std::numbers::pi / 360;
  c.odometry_noise.position = 0.02;
  c.disturbance.kind = DisturbanceSpec::Kind::current_wind;
  return c;
}

// An open-loop episode with scans and odometry, logged as CSV.
std::string runCsv(std::uint64_t seed) {
  Simulator sim(noisyConfig(seed));
  sim.reset(Pose2{5.0, -5.0, 0.1});
  std::string csv = Simulator::trajectoryCsvHeader();
  std::vector<float> ranges;
  for (int k = 0; k < 100; ++k) {
    const double s = std::sin(0.1 * k);
    sim.advance(0.1, {2.0 + s, 2.0 - s, 0.5 * s, -0.5 * s});
    if (k % 2 == 0) {
      sim.scan(ranges);
      char buf[32];
      std::snprintf(buf, sizeof buf, "#scan %.6f\n", ranges[0]);
      csv += buf;
    }
    const VesselState o = sim.odometry();
    char buf[64];
    std::snprintf(buf, sizeof buf, "#odom %.6f %.6f\n", o.x, o.y);
    csv += buf;
    sim.appendTrajectoryCsvRow(csv);
  }
  return csv;
}
}  // namespace

TEST(Simulator, ReachesTerminalSurgeSpeed) {
  SimulatorConfig c;
  c.world = World{};
  c.world.addDock(DockSpec{Pose2{100.0, 100.0, 0.0}});  // far away
  Simulator sim(c);
  sim.reset(Pose2{0, 0, 0});
  sim.advance(30.0, {6.0, 6.0, 0.0, 0.0});
  EXPECT_NEAR(sim.time(), 30.0, 1e-12);
  EXPECT_NEAR(sim.state().u, 2.0, 1e-6);
  EXPECT_NEAR(sim.state().y, 0.0, 1e-9);
  EXPECT_EQ(sim.actualThrusts()[0], sim.actualThrusts()[0]);
  EXPECT_NEAR(sim.actualThrusts()[0], 6.0, 1e-9);
}

TEST(Simulator, ThrusterLagDelaysTheForce) {
  Simulator sim{SimulatorConfig{}};
  sim.reset(Pose2{5, -5, 0});
  sim.step({6.0, 0.0, 0.0, 0.0});
  EXPECT_NEAR(sim.actualThrusts()[0], 6.0 * (1 - std::exp(-0.01 / 0.05)), 1e-12);
  EXPECT_EQ(sim.commandedThrusts()[0], 6.0);
  sim.step({9.0, 0.0, 0.0, 0.0});
  EXPECT_EQ(sim.commandedThrusts()[0], 6.0);  // saturated
}

TEST(Simulator, SameSeedSameBytesDifferentSeedDiffers) {
  const std::string a = runCsv(7), b = runCsv(7), c = runCsv(8);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_GT(a.size(), 5000u);
}

TEST(Simulator, StepScanAndCsvDoNotAllocate) {
  SimulatorConfig c = noisyConfig(5);
  c.world = loadWorldFile(worldFilePath("clutter"));
  c.disturbance.kind = DisturbanceSpec::Kind::current_wind;
  Simulator sim(c);
  sim.reset(Pose2{5.0, -5.0, 0.0});
  std::vector<float> ranges;
  std::string csv;
  csv.reserve(1 << 16);
  sim.scan(ranges);  // sizes the output once
  const long before = g_allocations.load();
  ASSERT_GT(before, 0);  // the counting operator new is in effect
  for (int k = 0; k < 50; ++k) {
    sim.advance(0.1, {1.0, 1.0, 0.2, -0.2});
    sim.scan(ranges);
    sim.appendTrajectoryCsvRow(csv);
    (void)sim.odometry();
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(sim.state().x, 5.0);
}

TEST(Simulator, ResetReplaysTheEpisode) {
  Simulator sim(noisyConfig(3));
  std::vector<float> r1, r2;
  sim.reset(Pose2{6, -5, 0});
  sim.advance(2.0, {1, 1, 0.5, 0.5});
  sim.scan(r1);
  const VesselState s1 = sim.state();
  sim.reset(Pose2{6, -5, 0});
  sim.advance(2.0, {1, 1, 0.5, 0.5});
  sim.scan(r2);
  EXPECT_EQ(r1, r2);
  EXPECT_EQ(s1.x, sim.state().x);
  EXPECT_EQ(s1.psi, sim.state().psi);
}

TEST(Simulator, CurrentCarriesAnUnpoweredVessel) {
  SimulatorConfig c;
  c.world = World{};
  c.world.addDock(DockSpec{Pose2{100.0, 100.0, 0.0}});
  c.disturbance.kind = DisturbanceSpec::Kind::current;
  c.disturbance.current = {0.1, std::numbers::pi / 2};
  Simulator sim(c);
  sim.reset(Pose2{0, 0, 0.7});
  sim.advance(40.0, {0, 0, 0, 0});
  // Drifts with the water: world velocity -> (0, 0.1).
  const VesselState& s = sim.state();
  const double vx = s.u * std::cos(s.psi) - s.v * std::sin(s.psi);
  const double vy = s.u * std::sin(s.psi) + s.v * std::cos(s.psi);
  EXPECT_NEAR(vx, 0.0, 1e-3);
  EXPECT_NEAR(vy, 0.1, 1e-3);
}

TEST(Simulator, WindGustsHaveTheConfiguredSpread) {
  WindSpec w;
  w.mean_force = 1.0;
  w.direction = 0.0;
  w.gust_sigma = 0.5;
  w.gust_time_constant = 2.0;
  WindDisturbance d(w);
  d.reset(11);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int k = 1; k <= n; ++k) {
    const BodyForce f = d.force(k * 0.05, VesselState{0, 0, 0, 0, 0, 0});
    sum += f.X;
    sum2 += f.X * f.X;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.05);
  EXPECT_NEAR(sd, 0.5, 0.05);
  // Heading 90 deg: a world +x force is a body -y force.
  WindSpec steady = w;
  steady.gust_sigma = 0.0;
  WindDisturbance s(steady);
  s.reset(1);
  const BodyForce f = s.force(0.1, VesselState{0, 0, std::numbers::pi / 2, 0, 0, 0});
  EXPECT_NEAR(f.X, 0.0, 1e-12);
  EXPECT_NEAR(f.Y, -1.0, 1e-12);
  EXPECT_NEAR(f.N, -0.1, 1e-12);
}

TEST(Simulator, WavesAreBoundedAndSeeded) {
  WaveDisturbance a(WavesSpec{}), b(WavesSpec{});
  a.reset(1);
  b.reset(2);
  double max_abs = 0.0, diff = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 0.01;
    const BodyForce fa = a.force(t, VesselState{0, 0, 0, 0, 0, 0});
    max_abs = std::max(max_abs, std::hypot(fa.X, fa.Y));
    diff += std::abs(fa.X - b.force(t, VesselState{0, 0, 0, 0, 0, 0}).X);
  }
  EXPECT_LE(max_abs, 3 * 0.5 + 1e-12);
  EXPECT_GT(max_abs, 0.2);
  EXPECT_GT(diff, 1.0);
}

TEST(Simulator, DrivingIntoTheBackWallIsACollision) {
  Simulator sim{SimulatorConfig{}};
  sim.reset(Pose2{8.0, -5.0, 0.0});
  for (int k = 0; k < 2000 && !sim.episode().finished(); ++k) sim.step({6, 6, 0, 0});
  EXPECT_EQ(sim.episode().outcome(), EpisodeOutcome::collision);
  EXPECT_TRUE(sim.contact());
  EXPECT_NEAR(sim.state().x, 12.0 - 0.05 - 0.75, 0.03);  // bow on the back wall's face
  const auto m = sim.episode().metrics();
  EXPECT_EQ(m.min_clearance, 0.0);
  EXPECT_GT(m.time_in_critical, 0.0);
}

TEST(Simulator, StartingDockedAndHoldingIsDocked) {
  SimulatorConfig c;
  c.episode.hold_time = 2.0;
  Simulator sim(c);
  sim.reset(Pose2{10.0, -5.0, 0.0});
  sim.advance(1.99, {0, 0, 0, 0});
  EXPECT_EQ(sim.episode().outcome(), EpisodeOutcome::running);
  sim.advance(0.02, {0, 0, 0, 0});
  EXPECT_EQ(sim.episode().outcome(), EpisodeOutcome::docked);
  EXPECT_NEAR(sim.episode().metrics().total_time, 0.01, 1e-12);
}

TEST(Simulator, ParametersFillTheConfig) {
  params::Parameters p("berth_sim");
  p.loadString(R"(berth_sim:
  ros__parameters:
    seed: 99
    physics:
      dt: 0.005
    vessel:
      m11: 13.0
    thrusters:
      t2:
        time_constant: 0.2
    world:
      file: clutter
      dock:
        pose: [0.0, 0.0, 1.5707963267948966]
      extra_walls: [1.0, 2.0, 0.0, 3.0, 0.2]
    lidar:
      num_rays: 720
      noise_sigma: 0.0
    disturbance:
      preset: current_wind
)",
               "test.yaml");
  const SimulatorConfig c = simulatorConfigFromParameters(p);
  EXPECT_NO_THROW(p.finalize());
  EXPECT_EQ(c.seed, 99u);
  EXPECT_EQ(c.physics_dt, 0.005);
  EXPECT_EQ(c.vessel.m11, 13.0);
  EXPECT_EQ(c.thrusters.thrusters[2].time_constant, 0.2);
  EXPECT_EQ(c.thrusters.thrusters[0].time_constant, 0.05);
  EXPECT_EQ(c.thrusters.thrusters[2].x, 0.45);
  ASSERT_EQ(c.world.berths.size(), 1u);
  EXPECT_NEAR(c.world.targetDock().entryPoint().y(), -2.0, 1e-12);
  // The slip's three walls, the quay, the extra wall, the moored boat (boats come last).
  ASSERT_EQ(c.world.walls.size(), 3u + 1u + 1u + 1u);
  EXPECT_EQ(c.world.walls[4].length, 3.0);
  EXPECT_EQ(c.world.walls[4].thickness, 0.2);
  EXPECT_EQ(c.world.walls.back().thickness, 1.2);
  EXPECT_EQ(c.lidar.num_rays, 720);
  EXPECT_NEAR(c.lidar.angle_increment, 2 * std::numbers::pi / 720, 1e-15);
  EXPECT_EQ(c.disturbance.kind, DisturbanceSpec::Kind::current_wind);
}

TEST(Simulator, BadParametersNameTheKey) {
  auto errorOf = [](const std::string& body) -> std::string {
    params::Parameters p("berth_sim");
    p.loadString("berth_sim:\n  ros__parameters:\n" + body, "bad.yaml");
    try {
      simulatorConfigFromParameters(p);
      p.finalize();
    } catch (const params::ParameterError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(errorOf("    world:\n      extra_walls: [1.0, 2.0, 3.0]\n").find("world.extra_walls"), std::string::npos);
  EXPECT_NE(errorOf("    world:\n      preset: paper\n").find("world.preset"), std::string::npos);
  EXPECT_NE(errorOf("    world:\n      file: harbour\n").find("worlds/harbour.yaml: cannot open world file"), std::string::npos);
  EXPECT_NE(errorOf("    world:\n      target: S9\n").find("world.target"), std::string::npos);
  EXPECT_NE(errorOf("    lidar:\n      nosie_sigma: 0.1\n").find("lidar.nosie_sigma"), std::string::npos);
  EXPECT_NE(errorOf("    physics:\n      dt: -1\n").find("physics.dt"), std::string::npos);
}
