// Synthetic scans for the perception tests: exact ray casting against segments (walls as their
// faces), seeded Gaussian range noise. No simulator needed.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/perception/dock_model.hpp"
#include "berth/perception/scan.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace berth::perception::test {

inline constexpr double kPi = std::numbers::pi;

/// A wall as a rectangle: centre-line segment plus thickness.
struct Box {
  Segment centre;
  double thickness = 0.1;
  std::array<Segment, 4> faces() const {
    const Vec2 u = (centre.b - centre.a).normalized();
    const Vec2 n(-u.y(), u.x());
    const double h = 0.5 * thickness;
    const Vec2 a0 = centre.a + h * n, a1 = centre.a - h * n, b0 = centre.b + h * n, b1 = centre.b - h * n;
    return {Segment{a0, b0}, Segment{a1, b1}, Segment{a0, a1}, Segment{b0, b1}};
  }
};

/// The dock's three walls as boxes (the sim's convention: the back wall closes the corners).
inline std::vector<Box> dockBoxes(const DockTemplate& tpl, const Pose2& dock) {
  std::vector<Box> out;
  for (const Segment& s : tpl.walls(dock)) out.push_back({s, tpl.wall_thickness});
  return out;
}

struct SyntheticScan {
  std::vector<float> ranges;
  double angle_min = -std::numbers::pi;
  double angle_increment = 2.0 * std::numbers::pi / 3600.0;
  double range_max = 50.0;
  ScanView view() const { return {angle_min, angle_increment, 0.1, range_max, ranges.data(), ranges.size()}; }
};

/// `rays` rays over 360° (3600: the paper's LiDAR) from a vessel at `pose` (world) against `boxes`
/// (world), sigma noise, seeded; beyond `range_max`: +inf (no return).
inline SyntheticScan castScan(const std::vector<Box>& boxes, const Pose2& pose, double sigma, std::uint64_t seed,
                              int rays = 3600, double range_max = 50.0) {
  SyntheticScan s;
  s.angle_increment = 2.0 * std::numbers::pi / rays;
  s.range_max = range_max;
  s.ranges.resize(static_cast<std::size_t>(rays));
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> noise(0.0, 1.0);  // only the determinism within a run matters here
  for (int i = 0; i < rays; ++i) {
    const double th = pose.psi + s.angle_min + i * s.angle_increment;
    const Vec2 d(std::cos(th), std::sin(th));
    double r = std::numeric_limits<double>::infinity();
    for (const Box& b : boxes) {
      for (const Segment& f : b.faces()) r = std::min(r, f.rayHit(pose.position(), d));
    }
    if (r > range_max) {
      s.ranges[static_cast<std::size_t>(i)] = std::numeric_limits<float>::infinity();
    } else {
      s.ranges[static_cast<std::size_t>(i)] = static_cast<float>(r + sigma * noise(gen));
    }
  }
  return s;
}

/// Points evenly along segment s with lateral Gaussian noise.
inline void addSegmentPoints(std::vector<Vec2>& pts, const Segment& s, int n, double sigma, std::mt19937_64& gen) {
  std::normal_distribution<double> noise(0.0, sigma);
  const Vec2 u = (s.b - s.a).normalized();
  const Vec2 nrm(-u.y(), u.x());
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) / n;
    pts.push_back(s.a + t * (s.b - s.a) + noise(gen) * nrm);
  }
}

}  // namespace berth::perception::test
