#include "berth/perception/scan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace berth::perception {

std::optional<std::string> scanGeometryProblem(const ScanView& scan) {
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  if (!std::isfinite(scan.angle_min) || std::abs(scan.angle_min) > kMaxScanAngle) {
    return "angle_min " + num(scan.angle_min) + ": expected a finite angle within ±" + num(kMaxScanAngle) + " rad";
  }
  const double inc = std::abs(scan.angle_increment);
  if (!std::isfinite(inc) || inc < kMinAngleIncrement || inc > 2.0 * std::numbers::pi) {
    return "angle_increment " + num(scan.angle_increment) + ": expected " + num(kMinAngleIncrement) +
           " <= |angle_increment| <= 2π rad";
  }
  if (scan.count > kMaxScanRays) {
    return std::to_string(scan.count) + " ranges: expected at most " + std::to_string(kMaxScanRays);
  }
  return std::nullopt;
}

void BeamTable::update(const ScanView& scan) {
  if (angle_min == scan.angle_min && angle_increment == scan.angle_increment && cos.size() == scan.count) return;
  cos.resize(scan.count);
  sin.resize(scan.count);
  for (std::size_t i = 0; i < scan.count; ++i) {
    const double th = scan.angle(i);
    cos[i] = std::cos(th);
    sin[i] = std::sin(th);
  }
  angle_min = scan.angle_min;
  angle_increment = scan.angle_increment;
}

void scanToPoints(const ScanView& scan, const Pose2& mount, double max_range, ScanPoints& out) {
  out.clear();
  if (scan.ranges == nullptr || scan.count == 0) return;
  out.beams.update(scan);
  const double* const cth = out.beams.cos.data();
  const double* const sth = out.beams.sin.data();
  const double r_min = std::max(0.0, std::isfinite(scan.range_min) ? scan.range_min : 0.0);
  const double r_max = std::min(std::isnan(scan.range_max) ? max_range : scan.range_max, max_range);
  out.xy.reserve(scan.count);
  out.ray.reserve(scan.count);
  const double c = std::cos(mount.psi), s = std::sin(mount.psi);
  for (std::size_t i = 0; i < scan.count; ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r < r_min || r > r_max) continue;
    const double lx = r * cth[i], ly = r * sth[i];
    out.xy.emplace_back(mount.x + c * lx - s * ly, mount.y + s * lx + c * ly);
    out.ray.push_back(static_cast<std::uint32_t>(i));
  }
}

}  // namespace berth::perception
