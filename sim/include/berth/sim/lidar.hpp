// Simulated 2D LiDAR: exact ray/rectangle intersection against every wall of the World.
//
// Contract: ranges[i] is the distance (m) along ray i at angle angle_min + i * angle_increment in
// the LiDAR frame (vessel pose composed with `mount`). No return within range_max -> +inf
// (REP 117), also for a dropped return. Noise is Gaussian (sigma), drawn from the caller's Rng
// only for rays that hit; the noisy range is clamped to >= range_min. A sensor inside a wall
// reads range_min. Allocation-free once `ranges` has num_rays capacity.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/core/rng.hpp"
#include "berth/sim/world.hpp"

#include <numbers>
#include <string>
#include <vector>

namespace berth::params {
class Parameters;
}

namespace berth::sim {

struct LidarSpec {
  int num_rays = 3600;
  double angle_min = -std::numbers::pi;
  double angle_increment = 2.0 * std::numbers::pi / 3600.0;
  double range_min = 0.1;
  double range_max = 50.0;
  double rate_hz = 5.0;
  double noise_sigma = 0.1;
  double dropout_probability = 0.0;
  Pose2 mount{};  ///< LiDAR frame in base_link
};

class LidarSimulator {
 public:
  explicit LidarSimulator(const LidarSpec& spec);

  const LidarSpec& spec() const { return spec_; }
  /// Fills `ranges` (resized to num_rays) for the vessel at `vessel_pose` in `world`.
  void scan(const World& world, const Pose2& vessel_pose, Rng& rng, std::vector<float>& ranges) const;
  /// The noise-free distance along one world-frame ray to the nearest wall, +inf if none.
  static double castRay(const World& world, const Vec2& origin, double angle);

 private:
  LidarSpec spec_;
  std::vector<double> cos_, sin_;  // per-ray direction in the LiDAR frame, precomputed
};

/// Reads lidar.model (paper | rplidar_a2 | hokuyo_ust20, default `default_model`; the model gives
/// the defaults of the keys below, berth/sim/lidar_realism.hpp) and lidar.{num_rays, angle_min,
/// angle_increment, range_min, range_max, rate_hz, noise_sigma, dropout_probability, mount}
/// (mount = [x m, y m, yaw rad] in base_link). For a 360-degree model angle_increment defaults
/// to 2 pi / num_rays when not given.
LidarSpec lidarSpecFromParameters(params::Parameters& p, const std::string& default_model = "paper");

}  // namespace berth::sim
