// Benchmark of berth_identify's fit (target: <= 5 s for a 120 s recording, issue #17). Prints
// one JSON object: the recording (120 s, odometry at 50 Hz, commands at 10 Hz, made with the core
// vessel model and the excitation in closed loop, odometry noise of the issue), and the median,
// min and max wall time of `identifyVessel` over --repeats runs.
//   berth_bench_identify [--repeats N] [--seconds S]
#include "berth/core/rng.hpp"
#include "berth/identify/excitation.hpp"
#include "berth/identify/identify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace bi = berth::identify;

int main(int argc, char** argv) {
  int repeats = 5;
  double seconds = 120.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--repeats")) repeats = std::max(1, std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::max(40.0, std::atof(argv[i + 1]));
  }
  berth::VesselParams v;
  v.m11 = 16.0, v.m22 = 30.0, v.m33 = 2.1, v.d11 = 7.5, v.d22 = 11.0, v.d33 = 1.8;
  v.d11q = 3.0, v.d22q = 6.0, v.d33q = 0.4;
  berth::ThrusterLayout layout = berth::ThrusterLayout::vesselDefault();
  for (auto& t : layout.thrusters) t.time_constant = 0.15;
  bi::Excitation ex(bi::ExcitationConfig{}, layout);
  berth::Rng rng(1, 5);
  bi::Recording rec;
  berth::VesselState s{0, 0, 0, 0, 0, 0};
  berth::Thrusts actual{}, cmd{};
  for (int k = 0; k <= static_cast<int>(seconds / 0.01 + 0.5); ++k) {
    const double t = k * 0.01;
    if (k % 10 == 0) rec.commands.push_back({t, cmd = ex.command(t, s)});
    if (k % 2 == 0) rec.odom.push_back({t, s.u + 0.02 * rng.normal(), s.v + 0.02 * rng.normal(),
                                        s.r + 0.3 * M_PI / 180.0 * rng.normal()});
    layout.updateActual(actual, cmd, 0.01);
    berth::vesselStepRk4(v, s, layout.toBodyForce(actual), 0.01);
  }
  std::vector<double> times;
  bi::IdentifyResult r;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    r = bi::identifyVessel(rec, layout);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(times.begin(), times.end());
  double worst = 0.0;
  const double truth[bi::kParameterCount] = {v.m11, v.m22, v.m33, v.d11, v.d22, v.d33, v.d11q, v.d22q, v.d33q, 0.15};
  for (int i = 0; i < bi::kParameterCount; ++i) {
    worst = std::max(worst, std::abs(r.value[static_cast<std::size_t>(i)] - truth[i]) / truth[i]);
  }
  std::printf(
      "{\"benchmark\":\"identify\",\"recording_s\":%.0f,\"odom_samples\":%zu,\"commands\":%zu,\"windows\":%d,"
      "\"iterations\":%d,\"repeats\":%d,\"median_s\":%.3f,\"min_s\":%.3f,\"max_s\":%.3f,\"target_s\":5.0,"
      "\"worst_relative_error\":%.4f}\n",
      seconds, rec.odom.size(), rec.commands.size(), r.windows, r.iterations, repeats, times[times.size() / 2],
      times.front(), times.back(), worst);
  return 0;
}
