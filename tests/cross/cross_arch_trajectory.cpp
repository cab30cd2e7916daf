// berth_cross_trajectory: the numbers an x86-64 and an aarch64 build must agree on, printed with
// every bit (%.17g round-trips a double). tests/cross/compare_trajectories.py compares two runs;
// tests/cross/run_aarch64.sh runs this natively and under qemu-aarch64. docs/portability.md.
//
// Lines, one record each ("kind index values..."):
//   noise   the rollouts' counter-based standard normals (the first lanes of a few counters)
//   sim     a simulator episode with LiDAR noise, odometry noise, current and wind (state, the
//           sum and an FNV-1a hash of every scan's float bits)
//   alloc   berth_core's thrust allocation (forces and yaw moment of a few thrust vectors)
//   mppi1   one controller cycle: the four commanded thrusts and the best sample cost
//   loop    a short MPPI closed loop (true dock pose): the pose at every control step
#include "closed_loop.hpp"

#include "berth/mppi/tools/noise.hpp"
#include "berth/sim/simulator.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <vector>

using namespace berth;

namespace {

std::uint64_t fnv1a(const std::vector<float>& v) {
  std::uint64_t h = 1469598103934665603ull;
  for (float f : v) {
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    for (int b = 0; b < 4; ++b) h = (h ^ ((bits >> (8 * b)) & 0xffu)) * 1099511628211ull;
  }
  return h;
}

void printNoise() {
  const auto key = mppi::CounterNoise::passKey(7, 3, 0);
  mppi::Lane z[4];
  for (std::uint32_t step = 0; step < 8; ++step) {
    mppi::CounterNoise::normals4(key, 16 * step, step, z);
    std::printf("noise %u", step);
    for (int j = 0; j < 4; ++j) std::printf(" %.9g %.9g", double(z[j][0]), double(z[j][mppi::kLanes - 1]));
    std::printf("\n");
  }
}

void printSimulator() {
  sim::SimulatorConfig c;
  c.seed = 7;
  c.world = sim::loadWorldFile(sim::worldFilePath("clutter"));
  c.lidar.num_rays = 720;
  c.lidar.angle_increment = 2 * std::numbers::pi / 720;
  c.odometry_noise.position = 0.02;
  c.disturbance.kind = sim::DisturbanceSpec::Kind::current_wind;
  sim::Simulator s(c);
  s.reset(Pose2{5.0, -5.0, 0.1});
  std::vector<float> ranges;
  for (int k = 0; k < 100; ++k) {  // 10 s
    const double w = std::sin(0.1 * k);
    s.advance(0.1, {2.0 + w, 2.0 - w, 0.5 * w, -0.5 * w});
    s.scan(ranges);
    double sum = 0;
    for (float r : ranges) sum += r;
    const VesselState o = s.odometry();
    const VesselState& x = s.state();
    std::printf("sim %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %016llx\n", k, x.x, x.y, x.psi, x.u,
                x.v, x.r, o.x, o.y, s.clearance(), sum, static_cast<unsigned long long>(fnv1a(ranges)));
  }
}

// berth_core's thrust allocation is compiled with GCC's default -ffp-contract=fast (unlike
// berth_simlib): x86-64 (-march=native) and aarch64 fuse different products, so the yaw moment of
// equal thrusts is +-1.6e-17 instead of 0. The simulator has its own product (no FMA) and does
// not use it; the controller's disturbance observer does.
void printAllocation() {
  const ThrusterLayout layout = ThrusterLayout::paperDefault();
  const Thrusts cases[] = {{0.3, 0.3, 0.3, 0.3}, {1.7, 1.7, 1.7, 1.7}, {2.0, -1.0, 0.5, 0.25}};
  for (std::size_t i = 0; i < std::size(cases); ++i) {
    const BodyForce f = layout.toBodyForce(cases[i]);
    std::printf("alloc %zu %.17g %.17g %.17g\n", i, f.X, f.Y, f.N);
  }
}

void printController() {
  // Fewer samples than shipped (2048) so that qemu runs it in seconds; the arithmetic is the same.
  const auto cfg = mppi::loop::loadConfig(mppi::defaultConfigFile(mppi::Profile::kBerth),
                                          {"mppi.threads=1", "mppi.samples=256"});
  const VesselState start{5.0, -6.0, 0.3, 0, 0, 0};
  {
    mppi::Controller ctrl(cfg, VesselParams{}, ThrusterLayout::paperDefault());
    const auto r = ctrl.compute(start, Thrusts{}, mppi::loop::defaultDock(), 0);
    std::printf("mppi1 0 %.17g %.17g %.17g %.17g %.17g\n", r.thrusts[0], r.thrusts[1], r.thrusts[2], r.thrusts[3],
                r.best_cost);
  }
  std::vector<Pose2> path;
  mppi::loop::runClosedLoop(cfg, start, mppi::loop::defaultDock(), 5.0, 1.0, 0.05, 1.0, 0.01, &path);
  for (std::size_t i = 0; i < path.size(); ++i)
    std::printf("loop %zu %.17g %.17g %.17g\n", i, path[i].x, path[i].y, path[i].psi);
}

}  // namespace

int main() {
  printNoise();
  printSimulator();
  printAllocation();
  printController();
  return 0;
}
