#include "berth/perception/scan.hpp"

#include <algorithm>
#include <cmath>

namespace berth::perception {

void scanToPoints(const ScanView& scan, const Pose2& mount, double max_range, ScanPoints& out) {
  out.clear();
  if (scan.ranges == nullptr || scan.count == 0) return;
  const double r_min = std::max(0.0, std::isfinite(scan.range_min) ? scan.range_min : 0.0);
  const double r_max = std::min(std::isnan(scan.range_max) ? max_range : scan.range_max, max_range);
  out.xy.reserve(scan.count);
  out.ray.reserve(scan.count);
  const double c = std::cos(mount.psi), s = std::sin(mount.psi);
  for (std::size_t i = 0; i < scan.count; ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r < r_min || r > r_max) continue;
    const double th = scan.angle(i);
    const double lx = r * std::cos(th), ly = r * std::sin(th);
    out.xy.emplace_back(mount.x + c * lx - s * ly, mount.y + s * lx + c * ly);
    out.ray.push_back(static_cast<std::uint32_t>(i));
  }
}

}  // namespace berth::perception
