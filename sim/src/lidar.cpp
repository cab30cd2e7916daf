#include "berth/sim/lidar.hpp"

#include "berth/core/parameters.hpp"
#include "berth/sim/lidar_realism.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace berth::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A wall seen from the ray origin, in the wall's own frame: the slab test then needs only the
// ray direction rotated by (lidar yaw - wall yaw).
struct WallInRayFrame {
  double ox, oy;    // ray origin in the wall frame
  double c, s;      // cos/sin of (lidar yaw - wall yaw)
  double hx, hy;    // half extents
};

// Slab test: entry distance of the ray origin + t*(dx, dy) into the box |x| <= hx, |y| <= hy.
// Returns +inf on a miss, 0 when the origin is inside. The box is closed: a ray running along a
// face hits it at the face's near end (the grazing case).
inline double slab(double ox, double oy, double dx, double dy, double hx, double hy) {
  double tnear = -kInf, tfar = kInf;
  if (std::abs(dx) < 1e-15) {
    if (std::abs(ox) > hx) return kInf;
  } else {
    const double inv = 1.0 / dx;
    double t1 = (-hx - ox) * inv, t2 = (hx - ox) * inv;
    if (t1 > t2) std::swap(t1, t2);
    tnear = t1;
    tfar = t2;
  }
  if (std::abs(dy) < 1e-15) {
    if (std::abs(oy) > hy) return kInf;
  } else {
    const double inv = 1.0 / dy;
    double t1 = (-hy - oy) * inv, t2 = (hy - oy) * inv;
    if (t1 > t2) std::swap(t1, t2);
    tnear = std::max(tnear, t1);
    tfar = std::min(tfar, t2);
  }
  if (tnear > tfar || tfar < 0.0) return kInf;
  return std::max(tnear, 0.0);
}

inline WallInRayFrame toRayFrame(const Wall& w, const Vec2& origin, double ray_frame_yaw) {
  const Vec2 o = w.pose().toLocal(origin);
  return {o.x(), o.y(), std::cos(ray_frame_yaw - w.yaw), std::sin(ray_frame_yaw - w.yaw), 0.5 * w.length,
          0.5 * w.thickness};
}

inline double nearestHit(const WallInRayFrame* walls, std::size_t n, double cr, double sr) {
  double best = kInf;
  for (std::size_t k = 0; k < n; ++k) {
    const WallInRayFrame& w = walls[k];
    const double dx = cr * w.c - sr * w.s;
    const double dy = sr * w.c + cr * w.s;
    best = std::min(best, slab(w.ox, w.oy, dx, dy, w.hx, w.hy));
  }
  return best;
}

}  // namespace

LidarSimulator::LidarSimulator(const LidarSpec& spec) : spec_(spec) {
  cos_.resize(static_cast<std::size_t>(spec_.num_rays));
  sin_.resize(static_cast<std::size_t>(spec_.num_rays));
  for (int i = 0; i < spec_.num_rays; ++i) {
    const double a = spec_.angle_min + i * spec_.angle_increment;
    cos_[static_cast<std::size_t>(i)] = std::cos(a);
    sin_[static_cast<std::size_t>(i)] = std::sin(a);
  }
}

double LidarSimulator::castRay(const World& world, const Vec2& origin, double angle) {
  double best = kInf;
  for (const Wall& w : world.walls) {
    const WallInRayFrame f = toRayFrame(w, origin, angle);
    best = std::min(best, slab(f.ox, f.oy, f.c, f.s, f.hx, f.hy));
  }
  return best;
}

void LidarSimulator::scan(const World& world, const Pose2& vessel_pose, Rng& rng, std::vector<float>& ranges) const {
  const Pose2 sensor = vessel_pose.compose(spec_.mount);
  // A handful of walls: a fixed stack buffer keeps the scan allocation-free.
  constexpr std::size_t kStack = 64;
  WallInRayFrame stack[kStack];
  std::vector<WallInRayFrame> heap;
  WallInRayFrame* walls = stack;
  if (world.walls.size() > kStack) {
    heap.resize(world.walls.size());
    walls = heap.data();
  }
  const std::size_t n = world.walls.size();
  for (std::size_t k = 0; k < n; ++k) walls[k] = toRayFrame(world.walls[k], sensor.position(), sensor.psi);

  const std::size_t rays = cos_.size();
  ranges.resize(rays);
  const bool noisy = spec_.noise_sigma > 0.0;
  const bool dropout = spec_.dropout_probability > 0.0;
  for (std::size_t i = 0; i < rays; ++i) {
    double r = nearestHit(walls, n, cos_[i], sin_[i]);
    if (r < kInf) {
      if (noisy) r = std::max(r + spec_.noise_sigma * rng.normal(), spec_.range_min);
      else r = std::max(r, spec_.range_min);
      if (r > spec_.range_max) r = kInf;
      if (dropout && rng.uniform() < spec_.dropout_probability) r = kInf;
    }
    ranges[i] = static_cast<float>(r);
  }
}

LidarSpec lidarSpecFromParameters(params::Parameters& p, const std::string& default_model) {
  const std::string model = p.declareString("lidar.model", default_model, lidarModelNames(),
                                            "sensor model giving the lidar.* defaults: paper (3600 rays, 50 m), "
                                            "rplidar_a2 (360 deg / 1 deg, 12 m), hokuyo_ust20 (270 deg / 0.5 deg, 20 m)");
  LidarSpec s = lidarModel(model);
  s.num_rays = static_cast<int>(p.declareInt("lidar.num_rays", s.num_rays, 1, 100000, "rays per scan"));
  s.angle_min = p.declareDouble("lidar.angle_min", s.angle_min, -2.0 * std::numbers::pi, 2.0 * std::numbers::pi,
                                "angle of ray 0 in the LiDAR frame (rad)");
  const double inc = lidarModelFullCircle(model) ? 2.0 * std::numbers::pi / s.num_rays : s.angle_increment;
  s.angle_increment = p.declareDouble("lidar.angle_increment", inc, 1e-6, 2.0 * std::numbers::pi,
                                      "angle between rays (rad); default 2 pi / num_rays (360-degree models)");
  s.range_min = p.declareDouble("lidar.range_min", s.range_min, 0.0, 10.0, "minimum range (m)");
  s.range_max = p.declareDouble("lidar.range_max", s.range_max, 0.1, 1000.0, "maximum range (m); beyond: +inf");
  s.rate_hz = p.declareDouble("lidar.rate_hz", s.rate_hz, 0.1, 100.0, "scan rate (Hz)");
  s.noise_sigma = p.declareDouble("lidar.noise_sigma", s.noise_sigma, 0.0, 10.0, "Gaussian range noise sigma (m)");
  s.dropout_probability =
      p.declareDouble("lidar.dropout_probability", s.dropout_probability, 0.0, 1.0, "chance a return is lost");
  const auto m = p.declareDoubleList("lidar.mount", {0.0, 0.0, 0.0}, 3, -100.0, 100.0,
                                     "LiDAR pose in base_link [x m, y m, yaw rad]");
  s.mount = {m[0], m[1], m[2]};
  if (s.range_min >= s.range_max) {
    throw params::ParameterError("parameter 'lidar.range_min' must be below 'lidar.range_max'");
  }
  return s;
}

}  // namespace berth::sim
