// Scan -> points. A LaserScan-like view of one 360° sweep is turned into 2D points in the VESSEL
// frame (eq. 11 plus the LiDAR mount pose): x = r cos θ, y = r sin θ in the sensor frame, then
// mount.toParent(). Non-finite returns (NaN, ±inf = no return), r < range_min and
// r > min(range_max, max_range) are dropped. Each point keeps the index of its ray, so later
// stages can reason about free space along the rays. No allocation once `out` has grown.
#pragma once

#include "berth/core/geometry.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace berth::perception {

/// One sweep, borrowed (the caller owns `ranges`). Ray i points at angle_min + i * angle_increment
/// in the sensor frame.
struct ScanView {
  double angle_min = 0.0;
  double angle_increment = 0.0;
  double range_min = 0.0;
  double range_max = std::numeric_limits<double>::infinity();
  const float* ranges = nullptr;
  std::size_t count = 0;

  double angle(std::size_t i) const { return angle_min + static_cast<double>(i) * angle_increment; }
};

/// The cosine and sine of each ray's angle in the sensor frame, for one scan geometry.
struct BeamTable {
  double angle_min = std::numeric_limits<double>::quiet_NaN();
  double angle_increment = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> cos, sin;

  /// Filled for `scan`'s geometry, unless it already is.
  void update(const ScanView& scan);
};

/// Points of one scan in the vessel frame, with the ray index each came from.
struct ScanPoints {
  std::vector<Vec2> xy;
  std::vector<std::uint32_t> ray;
  BeamTable beams;  ///< scanToPoints' cache: kept across clear(), refilled when the geometry changes

  std::size_t size() const { return xy.size(); }
  void clear() {
    xy.clear();
    ray.clear();
  }
};

/// Limits on a scan's angular geometry that the detector relies on (ray indices from angles must
/// fit an integer): |angle_min| <= kMaxScanAngle, kMinAngleIncrement <= |angle_increment| <= 2π,
/// at most kMaxScanRays rays.
inline constexpr double kMaxScanAngle = 16.0;          // rad, a few turns either way
inline constexpr double kMinAngleIncrement = 1e-6;     // rad
inline constexpr std::size_t kMaxScanRays = 1u << 20;  // rays per scan

/// What is wrong with `scan`'s geometry (angles, ray count), naming the field and the expected
/// value; nullopt for a usable scan. Ranges are not checked (bad returns are simply dropped).
std::optional<std::string> scanGeometryProblem(const ScanView& scan);

/// `mount` is the sensor pose in the vessel frame; `max_range` further limits the scan's range_max.
void scanToPoints(const ScanView& scan, const Pose2& mount, double max_range, ScanPoints& out);

}  // namespace berth::perception
