// LiDAR realism (realism.hpp, docs/realism.md): sensor models, the vessel's recent poses, and a
// scan with dropouts, spray returns, a mount error, latency and motion distortion.
//
// Contract: LidarRealism::scan(world, history, stamp, rng, ranges) gives the scan whose first ray
// was taken at `stamp`; ray i is taken at stamp + i * time_increment when motion_distortion is on
// (else all at stamp), from the vessel pose the history holds for that time, composed with
// lidar.mount and then the mount error. Range noise, clamping and the old lidar.dropout_probability
// are those of LidarSimulator::scan, drawn from the caller's LiDAR stream; realism dropouts (+inf,
// REP 117) and spray returns (a spurious return uniform in [range_min, spray_max_range] that
// replaces a farther one) draw from their own streams. Allocation-free once `ranges` is sized.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/core/rng.hpp"
#include "berth/sim/lidar.hpp"
#include "berth/sim/realism.hpp"
#include "berth/sim/world.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace berth::sim {

/// lidar.model names: paper (3600 rays, 360 deg, 50 m, sigma 0.1 m, 5 Hz), rplidar_a2 (360 deg /
/// 1 deg, 0.15-12 m, sigma 3 cm, 10 Hz), hokuyo_ust20 (270 deg / 0.5 deg, 0.06-20 m, sigma 2 cm,
/// 10 Hz). Throws std::invalid_argument on an unknown name.
const std::vector<std::string>& lidarModelNames();
LidarSpec lidarModel(const std::string& name);
/// True for the 360-degree models (their angle_increment defaults to 2 pi / num_rays).
bool lidarModelFullCircle(const std::string& name);

/// Time between two rays of a sweep (s): a mirror turning once per 1 / rate_hz.
double lidarTimeIncrement(const LidarSpec& spec);

/// The vessel's poses at the last physics steps (a ring buffer), linearly interpolated.
class PoseHistory {
 public:
  /// Holds `capacity` poses (at least 2).
  explicit PoseHistory(std::size_t capacity = 2);
  void clear();
  void push(double t, const Pose2& pose);
  /// The pose at t, interpolated; clamped to the oldest or newest pose outside the history.
  Pose2 at(double t) const;
  std::size_t size() const { return count_; }

 private:
  struct Entry {
    double t;
    Pose2 pose;
  };
  const Entry& entry(std::size_t i) const;  // 0 = oldest
  std::vector<Entry> ring_;
  std::size_t next_ = 0, count_ = 0;
};

class LidarRealism {
 public:
  LidarRealism(const LidarSpec& spec, const LidarErrorSpec& errors);
  void reset(std::uint64_t seed);
  const LidarErrorSpec& errors() const { return errors_; }
  double timeIncrement() const { return errors_.motion_distortion ? lidarTimeIncrement(spec_) : 0.0; }
  void scan(const World& world, const PoseHistory& history, double stamp, Rng& noise_rng,
            std::vector<float>& ranges);
  std::int64_t sprayReturns() const { return spray_count_; }

 private:
  double rangeOf(const World& world, const Pose2& vessel, std::size_t ray, Rng& noise_rng);

  LidarSpec spec_;
  LidarErrorSpec errors_;
  Pose2 true_mount_;
  Rng dropout_rng_, spray_rng_;
  std::int64_t spray_count_ = 0;
};

}  // namespace berth::sim
