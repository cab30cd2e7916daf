// LiDAR models, pose history and the realism scan (lidar_realism.hpp).
#include "berth/sim/lidar_realism.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace berth::sim {

namespace lidar_models {
constexpr double kDeg = std::numbers::pi / 180.0;
}  // namespace lidar_models

const std::vector<std::string>& lidarModelNames() {
  static const std::vector<std::string> names{"paper", "rplidar_a2", "hokuyo_ust20"};
  return names;
}

bool lidarModelFullCircle(const std::string& name) { return name != "hokuyo_ust20"; }

LidarSpec lidarModel(const std::string& name) {
  using lidar_models::kDeg;
  LidarSpec s;  // paper
  if (name == "paper") return s;
  if (name == "rplidar_a2") {
    s.num_rays = 360;
    s.angle_min = -std::numbers::pi;
    s.angle_increment = 2.0 * std::numbers::pi / 360.0;
    s.range_min = 0.15;
    s.range_max = 12.0;
    s.rate_hz = 10.0;
    s.noise_sigma = 0.03;
    return s;
  }
  if (name == "hokuyo_ust20") {
    s.num_rays = 541;
    s.angle_min = -135.0 * kDeg;
    s.angle_increment = 0.5 * kDeg;
    s.range_min = 0.06;
    s.range_max = 20.0;
    s.rate_hz = 10.0;
    s.noise_sigma = 0.02;
    return s;
  }
  throw std::invalid_argument("lidar model '" + name + "': expected paper, rplidar_a2 or hokuyo_ust20");
}

double lidarTimeIncrement(const LidarSpec& spec) {
  return spec.angle_increment / (2.0 * std::numbers::pi) / spec.rate_hz;
}

PoseHistory::PoseHistory(std::size_t capacity) : ring_(std::max<std::size_t>(capacity, 2)) {}

void PoseHistory::clear() { next_ = count_ = 0; }

void PoseHistory::push(double t, const Pose2& pose) {
  ring_[next_] = {t, pose};
  next_ = (next_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
}

const PoseHistory::Entry& PoseHistory::entry(std::size_t i) const {
  return ring_[(next_ + ring_.size() - count_ + i) % ring_.size()];
}

Pose2 PoseHistory::at(double t) const {
  if (count_ == 0) return {};
  if (t <= entry(0).t) return entry(0).pose;
  if (t >= entry(count_ - 1).t) return entry(count_ - 1).pose;
  // Uniform steps: start from the index the time suggests, then walk.
  std::size_t i = 1;
  const double span = entry(count_ - 1).t - entry(0).t;
  if (span > 0.0) {
    i = std::clamp<std::size_t>(static_cast<std::size_t>((t - entry(0).t) / span * static_cast<double>(count_ - 1)), 1,
                                count_ - 1);
  }
  while (i > 1 && entry(i - 1).t > t) --i;
  while (i < count_ - 1 && entry(i).t < t) ++i;
  const Entry& a = entry(i - 1);
  const Entry& b = entry(i);
  const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0;
  return {a.pose.x + w * (b.pose.x - a.pose.x), a.pose.y + w * (b.pose.y - a.pose.y),
          wrapAngle(a.pose.psi + w * wrapAngle(b.pose.psi - a.pose.psi))};
}

LidarRealism::LidarRealism(const LidarSpec& spec, const LidarErrorSpec& errors)
    : spec_(spec), errors_(errors), true_mount_(spec.mount.compose(errors.mount_error)) {
  reset(1);
}

void LidarRealism::reset(std::uint64_t seed) {
  dropout_rng_.reseed(seed, rng_stream::kLidarDropout);
  spray_rng_.reseed(seed, rng_stream::kLidarSpray);
  spray_count_ = 0;
}

double LidarRealism::rangeOf(const World& world, const Pose2& vessel, std::size_t ray, Rng& noise_rng) {
  const Pose2 sensor = vessel.compose(true_mount_);
  const double a = sensor.psi + spec_.angle_min + static_cast<double>(ray) * spec_.angle_increment;
  double r = LidarSimulator::castRay(world, sensor.position(), a);
  if (r < std::numeric_limits<double>::infinity()) {
    if (spec_.noise_sigma > 0.0) r += spec_.noise_sigma * noise_rng.normal();
    r = std::max(r, spec_.range_min);
    if (r > spec_.range_max) r = std::numeric_limits<double>::infinity();
    if (spec_.dropout_probability > 0.0 && noise_rng.uniform() < spec_.dropout_probability) {
      r = std::numeric_limits<double>::infinity();
    }
  }
  // Own streams, one draw per ray whatever the geometry: the draws do not depend on the world.
  if (errors_.dropout_probability > 0.0 && dropout_rng_.uniform() < errors_.dropout_probability) {
    r = std::numeric_limits<double>::infinity();
  }
  if (errors_.spray_probability > 0.0) {
    const bool spray = spray_rng_.uniform() < errors_.spray_probability;
    const double hi = std::min(std::max(errors_.spray_max_range, spec_.range_min), spec_.range_max);
    const double s = spray_rng_.uniform(spec_.range_min, hi);
    if (spray && s < r) {
      r = s;
      ++spray_count_;
    }
  }
  return r;
}

void LidarRealism::scan(const World& world, const PoseHistory& history, double stamp, Rng& noise_rng,
                        std::vector<float>& ranges) {
  const std::size_t rays = static_cast<std::size_t>(spec_.num_rays);
  ranges.resize(rays);
  const double dt_ray = timeIncrement();
  Pose2 vessel = history.at(stamp);
  for (std::size_t i = 0; i < rays; ++i) {
    if (dt_ray > 0.0) vessel = history.at(stamp + static_cast<double>(i) * dt_ray);
    ranges[i] = static_cast<float>(rangeOf(world, vessel, i, noise_rng));
  }
}

}  // namespace berth::sim
