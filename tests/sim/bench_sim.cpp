// berth_bench_sim: physics steps per second (one vessel step incl. thrusters, disturbance,
// clearance and episode judging) and LiDAR scan cost (3600 rays, noise on) in the paper and the
// clutter world. Prints one JSON object.
#include "berth/core/json_writer.hpp"
#include "berth/sim/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

using namespace berth;
using namespace berth;
using namespace berth::sim;
using Clock = std::chrono::steady_clock;

namespace {

double stepsPerSecond(const World& world, DisturbanceSpec::Kind dist) {
  SimulatorConfig c;
  c.world = world;
  c.disturbance.kind = dist;
  Simulator sim(c);
  const int n = 2'000'000;
  sim.reset(Pose2{5.0, -5.0, 0.0});
  const auto t0 = Clock::now();
  for (int i = 0; i < n; ++i) {
    if ((i & 1023) == 0) sim.reset(Pose2{5.0, -5.0, 0.0});  // stay in the approach region
    sim.step({1.0, 1.2, 0.3, -0.2});
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (sim.state().x < -1e9) std::puts("");  // keep the loop observable
  return n / s;
}

struct ScanStats {
  double median_us, p99_us;
};

ScanStats scanCost(const World& world) {
  LidarSimulator lidar{LidarSpec{}};
  Rng rng(1);
  std::vector<float> ranges;
  std::vector<double> us;
  const int n = 2000;
  us.reserve(n);
  for (int i = 0; i < n + 50; ++i) {
    const Pose2 pose{5.0 + 0.001 * (i % 100), -5.0, 0.01 * (i % 50)};
    const auto t0 = Clock::now();
    lidar.scan(world, pose, rng, ranges);
    const double d = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (i >= 50) us.push_back(d);  // first scans warm caches and size the output
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us[static_cast<std::size_t>(0.99 * (us.size() - 1))]};
}

}  // namespace

int main() {
  const World paper = World::paper(), clutter = loadWorldFile(worldFilePath("clutter"));
  const ScanStats sp = scanCost(paper), sc = scanCost(clutter);
  JsonObjectWriter w;
  w.string("benchmark", "berth_sim")
      .number("physics_dt", SimulatorConfig{}.physics_dt, 3)
      .number("physics_steps_per_s", stepsPerSecond(paper, DisturbanceSpec::Kind::none), 0)
      .number("physics_steps_per_s_clutter_current_wind", stepsPerSecond(clutter, DisturbanceSpec::Kind::current_wind),
              0)
      .integer("lidar_rays", LidarSpec{}.num_rays)
      .integer("lidar_walls_paper", static_cast<std::int64_t>(paper.walls.size()))
      .number("lidar_scan_us_median_paper", sp.median_us, 1)
      .number("lidar_scan_us_p99_paper", sp.p99_us, 1)
      .integer("lidar_walls_clutter", static_cast<std::int64_t>(clutter.walls.size()))
      .number("lidar_scan_us_median_clutter", sc.median_us, 1)
      .number("lidar_scan_us_p99_clutter", sc.p99_us, 1);
  std::puts(w.str().c_str());
  return 0;
}
