// berth_bench_mppi: time per control cycle of the MPPI controller with the full cost of a
// profile, from a fixed state in front of the default dock.
//   berth_bench_mppi --samples 2048 --horizon 64 --threads 1 [--profile berth|paper] [--cycles N]
//   berth_bench_mppi --table      (K x T x threads sweep, one JSON line each)
#include "berth/mppi/controller.hpp"

#include "berth/common/parameters.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace berth;

namespace {

mppi::DockEstimate defaultDock() {
  mppi::DockEstimate d;
  d.valid = true;
  d.dock = {10.0, -5.0, 0.0};
  d.entry = {8.0, -5.0};
  d.walls = {{{8.0, -3.25}, {12.0, -3.25}}, {{8.0, -6.75}, {12.0, -6.75}}, {{12.0, -6.75}, {12.0, -3.25}}};
  return d;
}

struct Timing {
  double median, p99, mean, min;
};

Timing run(const std::string& profile, int k, int t, int threads, int cycles) {
  params::Parameters p("berth_mppi");
  p.loadFile(mppi::defaultConfigFile(profile == "paper" ? mppi::Profile::kPaper : mppi::Profile::kBerth));
  p.setOverride("mppi.samples=" + std::to_string(k));
  p.setOverride("mppi.horizon=" + std::to_string(t));
  p.setOverride("mppi.threads=" + std::to_string(threads));
  p.setOverride("mppi.visualization_samples=0");
  mppi::Controller c(mppi::controllerConfigFromParameters(p), sim::VesselParams{}, sim::ThrusterLayout::paperDefault());
  p.finalize();
  const auto dock = defaultDock();
  sim::VesselState s{5.0, -6.0, 0.3, 0.1, 0.0, 0.0};
  sim::Thrusts actual{};
  std::vector<double> ms;
  const int warmup = 20;
  for (int i = 0; i < warmup + cycles; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = c.compute(s, actual, dock, std::uint64_t(i));
    const double dt = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    actual = r.thrusts;
    if (i >= warmup) ms.push_back(dt);
  }
  std::sort(ms.begin(), ms.end());
  double sum = 0;
  for (double v : ms) sum += v;
  const auto q = [&](double f) { return ms[std::min(ms.size() - 1, std::size_t(f * double(ms.size())))]; };
  return {q(0.5), q(0.99), sum / double(ms.size()), ms.front()};
}

void print(const std::string& profile, int k, int t, int threads, const Timing& tm) {
  std::printf("{\"profile\": \"%s\", \"samples\": %d, \"horizon\": %d, \"threads\": %d, \"ms_median\": %.4f, "
              "\"ms_p99\": %.4f, \"ms_mean\": %.4f, \"ms_min\": %.4f, \"ns_per_sample_step\": %.2f}\n",
              profile.c_str(), k, t, threads, tm.median, tm.p99, tm.mean, tm.min, tm.median * 1e6 / (double(k) * t));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int k = 2048, t = 64, threads = 1, cycles = 300;
  std::string profile = "berth";
  bool table = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--samples") k = std::stoi(next());
    else if (a == "--horizon") t = std::stoi(next());
    else if (a == "--threads") threads = std::stoi(next());
    else if (a == "--cycles") cycles = std::stoi(next());
    else if (a == "--profile") profile = next();
    else if (a == "--table") table = true;
    else {
      std::fprintf(stderr,
                   "usage: berth_bench_mppi [--samples K] [--horizon T] [--threads N] [--profile berth|paper] "
                   "[--cycles N] [--table]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  if (profile != "berth" && profile != "paper") {
    std::fprintf(stderr, "--profile must be berth or paper\n");
    return 2;
  }
  try {
    if (!table) {
      print(profile, k, t, threads, run(profile, k, t, threads, cycles));
      return 0;
    }
    for (int kk : {256, 512, 1024, 2048, 4096})
      for (int tt : {30, 64})
        for (int th : {1, 2}) print(profile, kk, tt, th, run(profile, kk, tt, th, cycles));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "berth_bench_mppi: %s\n", e.what());
    return 2;
  }
  return 0;
}
