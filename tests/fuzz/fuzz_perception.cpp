// libFuzzer target: scan -> detection (DockPerception::process: DBSCAN, GMM, RANSAC, Ceres,
// tracking) on fuzzed scans. Input layout: 6 doubles (angle_min, angle_increment, range_min,
// range_max, vessel x, vessel y) then float ranges (at most 1440), any bit pattern (NaN, inf,
// negative, huge); the same ranges are processed in up to three successive scans so the tracker
// sees an update. Contract: no crash, no UB, no exception, finite-or-not-detected output.
#include "berth/perception/tracker.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {
double takeDouble(const std::uint8_t*& p, std::size_t& n) {
  double d = 0.0;
  if (n >= sizeof d) {
    std::memcpy(&d, p, sizeof d);
    p += sizeof d;
    n -= sizeof d;
  }
  return d;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::uint8_t* p = data;
  std::size_t n = size;
  berth::perception::ScanView scan;
  scan.angle_min = takeDouble(p, n);
  scan.angle_increment = takeDouble(p, n);
  scan.range_min = takeDouble(p, n);
  scan.range_max = takeDouble(p, n);
  berth::Pose2 pose;
  pose.x = takeDouble(p, n);
  pose.y = takeDouble(p, n);
  std::vector<float> ranges(std::min<std::size_t>(n / sizeof(float), 1440));
  if (!ranges.empty()) std::memcpy(ranges.data(), p, ranges.size() * sizeof(float));
  scan.ranges = ranges.data();
  scan.count = ranges.size();

  static berth::perception::DockPerception* perception = nullptr;
  delete perception;  // fresh tracker per input: inputs must be reproducible on their own
  perception = new berth::perception::DockPerception();
  for (int k = 0; k < 3; ++k) {
    const auto est = perception->process(0.2 * k, scan, pose);
    if (est.detected && !est.dock.finite()) {
      std::abort();  // a detection must be a finite pose
    }
  }
  return 0;
}
