// berth_bench_mppi: time per control cycle of the MPPI controller with the full cost of a
// profile, from a fixed state in front of the default dock.
//   berth_bench_mppi --samples 2048 --horizon 64 --threads 1 [--profile berth|paper] [--cycles N]
//   berth_bench_mppi --table      (K x T x threads sweep, one JSON line each)
//   berth_bench_mppi --speedup [--threads N]   (1 vs N threads, interleaved in one time window)
#include "berth/mppi/controller.hpp"

#include "berth/core/parameters.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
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

Timing summarize(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  double sum = 0;
  for (double v : ms) sum += v;
  const auto q = [&](double f) { return ms[std::min(ms.size() - 1, std::size_t(f * double(ms.size())))]; };
  return {q(0.5), q(0.99), sum / double(ms.size()), ms.front()};
}

// One controller at a fixed state in front of the default dock, stepped cycle by cycle.
class Bench {
 public:
  Bench(const std::string& profile, int k, int t, int threads) {
    params::Parameters p("berth_mppi");
    p.loadFile(mppi::defaultConfigFile(profile == "paper" ? mppi::Profile::kPaper : mppi::Profile::kBerth));
    p.setOverride("mppi.samples=" + std::to_string(k));
    p.setOverride("mppi.horizon=" + std::to_string(t));
    p.setOverride("mppi.threads=" + std::to_string(threads));
    p.setOverride("mppi.visualization_samples=0");
    controller_ = std::make_unique<mppi::Controller>(mppi::controllerConfigFromParameters(p), VesselParams{},
                                                     ThrusterLayout::paperDefault());
    p.finalize();
  }
  /// Wall time of one control cycle (ms).
  double cycle() {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = controller_->compute(state_, actual_, dock_, cycle_++);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    actual_ = r.thrusts;
    return ms;
  }

 private:
  std::unique_ptr<mppi::Controller> controller_;
  mppi::DockEstimate dock_ = defaultDock();
  VesselState state_{5.0, -6.0, 0.3, 0.1, 0.0, 0.0};
  Thrusts actual_{};
  std::uint64_t cycle_ = 0;
};

constexpr int kWarmup = 20;

Timing run(const std::string& profile, int k, int t, int threads, int cycles) {
  Bench b(profile, k, t, threads);
  for (int i = 0; i < kWarmup; ++i) b.cycle();
  std::vector<double> ms;
  for (int i = 0; i < cycles; ++i) ms.push_back(b.cycle());
  return summarize(std::move(ms));
}

void print(const std::string& profile, int k, int t, int threads, const Timing& tm) {
  std::printf("{\"profile\": \"%s\", \"samples\": %d, \"horizon\": %d, \"threads\": %d, \"ms_median\": %.4f, "
              "\"ms_p99\": %.4f, \"ms_mean\": %.4f, \"ms_min\": %.4f, \"ns_per_sample_step\": %.2f}\n",
              profile.c_str(), k, t, threads, tm.median, tm.p99, tm.mean, tm.min, tm.median * 1e6 / (double(k) * t));
  std::fflush(stdout);
}

// Speed-up measured in one time window: a 1-thread and an N-thread controller take turns in
// blocks of 60 cycles, so a slow spell of the machine weighs on both alike. The first 10 cycles
// of each block are not counted: they pay for the caches the other controller evicted and for
// waking the pool's worker, which sleeps while the other controller runs.
void speedup(const std::string& profile, int k, int t, int threads, int cycles) {
  Bench one(profile, k, t, 1), many(profile, k, t, threads);
  for (int i = 0; i < kWarmup; ++i) {
    one.cycle();
    many.cycle();
  }
  std::vector<double> a, b;
  constexpr int kBlock = 60, kRewarm = 10;
  while (static_cast<int>(a.size()) < cycles) {
    for (int i = 0; i < kBlock; ++i) {
      const double ms = one.cycle();
      if (i >= kRewarm) a.push_back(ms);
    }
    for (int i = 0; i < kBlock; ++i) {
      const double ms = many.cycle();
      if (i >= kRewarm) b.push_back(ms);
    }
  }
  const Timing t1 = summarize(a), tn = summarize(b);
  std::printf("{\"profile\": \"%s\", \"samples\": %d, \"horizon\": %d, \"threads\": %d, \"ms_median\": %.4f, "
              "\"ms_p99\": %.4f, \"ms_median_1_thread\": %.4f, \"ms_p99_1_thread\": %.4f, \"speedup\": %.3f, "
              "\"p99_over_median\": %.3f}\n",
              profile.c_str(), k, t, threads, tn.median, tn.p99, t1.median, t1.p99, t1.median / tn.median,
              tn.p99 / tn.median);
  std::fflush(stdout);
}

int parseInt(const std::string& flag, const std::string& v, int lo, int hi) {
  std::size_t used = 0;
  int out = 0;
  try {
    out = std::stoi(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty() || out < lo || out > hi) {
    std::fprintf(stderr, "berth_bench_mppi: %s '%s': expected an integer in [%d, %d]\n", flag.c_str(), v.c_str(), lo, hi);
    std::exit(2);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int k = 2048, t = 64, threads = 1, cycles = 300;
  std::string profile = "berth";
  bool table = false, compare = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--samples") k = parseInt(a, next(), 16, 1 << 20);
    else if (a == "--horizon") t = parseInt(a, next(), 1, 10000);
    else if (a == "--threads") threads = parseInt(a, next(), 1, 256);
    else if (a == "--cycles") cycles = parseInt(a, next(), 1, 1000000);
    else if (a == "--profile") profile = next();
    else if (a == "--table") table = true;
    else if (a == "--speedup") compare = true;
    else {
      std::fprintf(stderr,
                   "usage: berth_bench_mppi [--samples K] [--horizon T] [--threads N] [--profile berth|paper] "
                   "[--cycles N] [--table | --speedup]\n");
      return a == "--help" ? 0 : 2;
    }
  }
  if (profile != "berth" && profile != "paper") {
    std::fprintf(stderr, "berth_bench_mppi: --profile '%s': expected berth or paper\n", profile.c_str());
    return 2;
  }
  try {
    if (compare) {
      speedup(profile, k, t, threads == 1 ? 2 : threads, cycles);
      return 0;
    }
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
