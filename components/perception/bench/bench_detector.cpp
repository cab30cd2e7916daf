// berth_bench_detector: accuracy and speed of the dock detector on seeded simulator scans
// (LiDAR sigma 0.1 m, 3600 rays), per start region and world preset. Prints a table and a JSON
// object. Ground truth "visible walls" comes from a noise-free scan: a wall counts when at least
// 15 returns hit it spread over >= 0.8 m.
#include "berth/perception/berth_survey.hpp"
#include "berth/perception/detector.hpp"
#include "berth/core/rng.hpp"
#include "berth/testing/scenes.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <time.h>

using namespace berth;
using namespace berth::perception;

namespace {

double cpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

struct Region {
  const char* name;
  double x0, x1, y0, y1, psi0, psi1;  // degrees for psi
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double idx = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(idx));
  const auto hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
}

double wallDistance(const Wall& w, const Vec2& p) {
  const Vec2 d(std::cos(w.yaw), std::sin(w.yaw));
  const Vec2 c(w.x, w.y);
  return Segment{c - 0.5 * w.length * d, c + 0.5 * w.length * d}.distanceTo(p) - 0.5 * w.thickness;
}

ScanView view(const testing::SceneLidar& s, const std::vector<float>& r) {
  return {s.angleMin(), s.angleIncrement(), s.rangeMin(), s.rangeMax(), r.data(), r.size()};
}

struct Row {
  std::string name;
  int poses = 0, multi = 0, multi_detected = 0, u_views = 0, one = 0, one_detected = 0, one_wrong = 0;
  std::vector<double> ce, oe, ce_u, oe_u, t, cpu;
};

constexpr const char* kUsage =
    "usage: berth_bench_detector [N] [v] [--region PRESET/REGION]\n"
    "  N        poses per region (default 200)\n"
    "  v        print every missed or wrong detection\n"
    "  --region only that region (e.g. clutter/front), without the speed and survey parts: for a profiler\n";

struct Args {
  int n = 200;
  bool verbose = false;
  std::string region;  ///< empty: every region, then the speed and survey parts
};

/// The command line, or exit 2 with what was wrong.
Args parseArgs(int argc, char** argv) {
  Args a;
  auto bad = [](const std::string& why) {
    std::fprintf(stderr, "berth_bench_detector: %s\n%s", why.c_str(), kUsage);
    std::exit(2);
  };
  bool have_n = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::printf("%s", kUsage);
      std::exit(0);
    } else if (arg == "v") {
      a.verbose = true;
    } else if (arg == "--region") {
      if (i + 1 >= argc) bad("--region: expected PRESET/REGION, e.g. clutter/front");
      a.region = argv[++i];
    } else if (!have_n && !arg.empty() && arg.find_first_not_of("0123456789") == std::string::npos &&
               arg.size() < 7 && std::atoi(arg.c_str()) > 0) {
      a.n = std::atoi(arg.c_str());
      have_n = true;
    } else {
      bad("unexpected argument '" + arg + "' (N must be a positive integer below 1000000)");
    }
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parseArgs(argc, argv);
  const int n = args.n;
  const bool verbose = args.verbose;
  const Region regions[] = {{"front", 4, 8, -7, -3, -45, 45},
                            {"side", 8, 12, -2, 1, -90, 0},
                            {"behind", 14, 17, -8, -2, -180, 180},
                            {"far-front", -10, 4, -9, -1, -45, 45}};
  const testing::SceneLidar lidar, lidar_exact(0.0);
  DetectorConfig cfg;
  DockDetector det(cfg);
  std::vector<float> ranges, truth;
  std::vector<Row> rows;

  for (const char* preset : {"paper", "clutter"}) {
    const testing::Scene world = testing::Scene::preset(preset);
    const DockSpec& dock = world.targetDock();
    const auto dock_walls = dock.walls();
    for (const Region& reg : regions) {
      Row row;
      row.name = std::string(preset) + "/" + reg.name;
      if (!args.region.empty() && row.name != args.region) continue;
      Rng pose_rng(42, rng_stream::kStartPose);
      Rng noise(7, rng_stream::kLidar);
      while (row.poses < n) {
        const Pose2 pose{pose_rng.uniform(reg.x0, reg.x1), pose_rng.uniform(reg.y0, reg.y1),
                         degToRad(pose_rng.uniform(reg.psi0, reg.psi1))};
        bool clear = true;
        for (const auto& w : world.walls()) clear = clear && wallDistance(w, pose.position()) > 0.9;
        if (!clear) continue;
        ++row.poses;
        lidar_exact.scan(world, pose, noise, truth);
        int visible = 0;
        for (const auto& w : dock_walls) {
          int cnt = 0;
          double lo = 1e9, hi = -1e9;
          const Vec2 d(std::cos(w.yaw), std::sin(w.yaw));
          for (std::size_t i = 0; i < truth.size(); ++i) {
            if (!std::isfinite(truth[i]) || truth[i] > cfg.max_range) continue;
            const double th = pose.psi + lidar.angleMin() + static_cast<double>(i) * lidar.angleIncrement();
            const Vec2 p = pose.position() + truth[i] * Vec2(std::cos(th), std::sin(th));
            if (wallDistance(w, p) < 0.01) {
              ++cnt;
              lo = std::min(lo, d.dot(p));
              hi = std::max(hi, d.dot(p));
            }
          }
          visible += cnt >= 15 && hi - lo >= 0.8;
        }
        lidar.scan(world, pose, noise, ranges);
        const double c0 = cpuMs();
        const DockMeasurement m = det.detect(view(lidar, ranges), pose);
        row.cpu.push_back(cpuMs() - c0);
        row.t.push_back(m.processing_time_ms);
        const double ce = (m.dock.position() - dock.pose.position()).norm();
        const double oe = std::abs(radToDeg(wrapAngle(m.dock.psi - dock.pose.psi)));
        if (visible >= 2) {
          ++row.multi;
          row.u_views += visible == 3;
          if (m.detected) {
            ++row.multi_detected;
            row.ce.push_back(ce);
            row.oe.push_back(oe);
            if (verbose && (ce > 0.1 || oe > 2.0)) {
              std::printf("WRONG %s pose (%.2f, %.2f, %.1f) vis %d ce %.3f oe %.2f q %.2f\n", row.name.c_str(), pose.x, pose.y,
                          radToDeg(pose.psi), visible, ce, oe, m.quality);
            }
            if (visible == 3) {
              row.ce_u.push_back(ce);
              row.oe_u.push_back(oe);
            }
          } else if (verbose) {
            std::printf("MISS %s pose (%.2f, %.2f, %.1f) vis %d det-vis %d q %.2f hyps %d rms %.3f ce %.3f oe %.2f\n",
                      row.name.c_str(), pose.x, pose.y, radToDeg(pose.psi), visible, m.visible_walls, m.quality,
                      m.hypotheses, m.fit_rms, ce, oe);
          }
        } else {
          ++row.one;
          if (m.detected) {
            ++row.one_detected;
            row.one_wrong += ce > 0.3 || oe > 5.0;
            if (verbose && (ce > 0.3 || oe > 5.0)) {
              std::printf("WRONG-1W %s pose (%.2f, %.2f, %.1f) vis %d det-vis %d ce %.3f oe %.2f q %.2f\n", row.name.c_str(), pose.x, pose.y,
                          radToDeg(pose.psi), visible, m.visible_walls, ce, oe, m.quality);
            }
          }
        }
      }
      rows.push_back(std::move(row));
    }
  }

  if (!args.region.empty() && rows.empty()) {
    std::fprintf(stderr, "berth_bench_detector: --region '%s': expected one of paper|clutter / front|side|behind|far-front\n",
                 args.region.c_str());
    return 2;
  }
  // Speed: one front view, fresh noise each time.
  std::vector<double> st, sc;
  if (args.region.empty()) {
    const testing::Scene world = testing::Scene::preset("paper");
    Rng noise(99, rng_stream::kLidar);
    const Pose2 pose{6.0, -5.0, 0.0};
    for (int i = 0; i < 500; ++i) {
      lidar.scan(world, pose, noise, ranges);
      const double c0 = cpuMs();
      st.push_back(det.detect(view(lidar, ranges), pose).processing_time_ms);
      sc.push_back(cpuMs() - c0);
    }
  }

  // The berth survey (berths.survey): every slip of the marina, seen from its basin.
  std::vector<double> survey_ms;
  if (args.region.empty()) {
    const testing::Scene marina = testing::Scene::preset("marina");
    Rng noise(7, rng_stream::kLidar), where(8);
    const SurveyConfig sc_cfg;
    ScanPoints pts;
    for (int i = 0; i < 300; ++i) {
      const Pose2 pose{where.uniform(4.0, 11.0), where.uniform(-14.0, 6.0), where.uniform(-3.14159, 3.14159)};
      lidar.scan(marina, pose, noise, ranges);
      const ScanView v = view(lidar, ranges);
      const auto t0 = std::chrono::steady_clock::now();
      scanToPoints(v, Pose2{}, cfg.max_range, pts);
      const auto slips = findSlips(extractFaces(pts, Vec2::Zero(), v.angle_increment, sc_cfg), pts, v, Pose2{}, sc_cfg);
      survey_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (slips.size() > 1000) std::printf("?");  // keeps the call
    }
  }

  std::printf("%-18s %5s %5s %7s %5s %8s %8s %8s %8s %8s %8s %6s %6s %7s %7s %7s %7s\n", "region", "poses", ">=2w", "det%",
              "3w", "ce50cm", "ce95cm", "oe50deg", "oe95deg", "U:ce50", "U:oe50", "1w", "1wdet", "t50ms", "t99ms", "cpu50", "cpu99");
  for (const Row& r : rows) {
    std::printf("%-18s %5d %5d %7.2f %5d %8.2f %8.2f %8.3f %8.3f %8.2f %8.3f %6d %6d %7.3f %7.3f %7.3f %7.3f\n", r.name.c_str(), r.poses,
                r.multi, r.multi ? 100.0 * r.multi_detected / r.multi : std::nan(""), r.u_views, 100 * quantile(r.ce, 0.5),
                100 * quantile(r.ce, 0.95), quantile(r.oe, 0.5), quantile(r.oe, 0.95), 100 * quantile(r.ce_u, 0.5),
                quantile(r.oe_u, 0.5), r.one, r.one_detected, quantile(r.t, 0.5), quantile(r.t, 0.99), quantile(r.cpu, 0.5), quantile(r.cpu, 0.99));
  }
  if (args.region.empty()) {
    std::printf("speed (front view (6,-5,0), 500 scans): wall median %.3f ms, p99 %.3f ms; thread CPU median %.3f ms, p99 %.3f ms\n",
                quantile(st, 0.5), quantile(st, 0.99), quantile(sc, 0.5), quantile(sc, 0.99));
    std::printf("survey (marina, 300 basin views, every slip): wall median %.3f ms, p99 %.3f ms\n", quantile(survey_ms, 0.5),
                quantile(survey_ms, 0.99));
    std::printf("{\"speed\": {\"median_ms\": %.4f, \"p99_ms\": %.4f, \"cpu_median_ms\": %.4f, \"cpu_p99_ms\": %.4f}, "
                "\"survey_marina\": {\"views\": 300, \"median_ms\": %.4f, \"p99_ms\": %.4f}, \"regions\": [",
                quantile(st, 0.5), quantile(st, 0.99), quantile(sc, 0.5), quantile(sc, 0.99), quantile(survey_ms, 0.5),
                quantile(survey_ms, 0.99));
  } else {
    std::printf("{\"speed\": null, \"survey_marina\": null, \"regions\": [");
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    auto js = [](double v) { return std::isfinite(v) ? v : -1.0; };
    std::printf("%s{\"name\": \"%s\", \"poses\": %d, \"two_wall_views\": %d, \"detection_rate\": %.4f, "
                "\"center_err_m\": {\"median\": %.4f, \"p95\": %.4f}, \"orient_err_deg\": {\"median\": %.4f, \"p95\": %.4f}, "
                "\"u_views\": %d, \"u_center_err_median_m\": %.4f, \"u_orient_err_median_deg\": %.4f, "
                "\"one_wall_views\": %d, \"one_wall_detected\": %d, \"one_wall_wrong_confident\": %d, "
                "\"time_ms\": {\"median\": %.4f, \"p99\": %.4f}, \"cpu_ms\": {\"median\": %.4f, \"p99\": %.4f}}",
                i ? ", " : "", r.name.c_str(), r.poses, r.multi, r.multi ? static_cast<double>(r.multi_detected) / r.multi : -1.0,
                js(quantile(r.ce, 0.5)), js(quantile(r.ce, 0.95)), js(quantile(r.oe, 0.5)), js(quantile(r.oe, 0.95)), r.u_views,
                js(quantile(r.ce_u, 0.5)), js(quantile(r.oe_u, 0.5)), r.one, r.one_detected, r.one_wrong,
                js(quantile(r.t, 0.5)), js(quantile(r.t, 0.99)), js(quantile(r.cpu, 0.5)), js(quantile(r.cpu, 0.99)));
  }
  std::printf("]}\n");
  return 0;
}
