// Scoring of dock pose hypotheses: support of the scan points near the template, and free space
// along the rays (a ray that passes through a predicted wall counts against it).
#include "berth/perception/detector_stages.hpp"

#include "template_residual.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace berth::perception {
namespace {

constexpr double kPi = std::numbers::pi;

using PointSpan = std::pair<std::size_t, std::size_t>;  ///< points [first, second)

/// The points of rays [r0, r1] (points are in ray order).
PointSpan pointsOfRays(const ScanPoints& points, long r0, long r1) {
  const auto& ray = points.ray;
  const auto i0 = std::lower_bound(ray.begin(), ray.end(), static_cast<std::uint32_t>(std::max(0L, r0)));
  const auto i1 = std::upper_bound(ray.begin(), ray.end(), static_cast<std::uint32_t>(std::max(0L, r1)));
  return {static_cast<std::size_t>(i0 - ray.begin()), static_cast<std::size_t>(std::max(i0, i1) - ray.begin())};
}

/// Only the points of the rays that can reach within `band` of the template centred at `c`: one
/// span, or two where a 360° scan wraps.
std::array<PointSpan, 2> pointSpansNear(const ScoringScan& s, const Vec2& c, double band) {
  const double R = s.radius, inc = s.inc;
  std::array<PointSpan, 2> spans{{{0, s.points.size()}, {0, 0}}};
  const Vec2 to_c = c - s.sensor;
  const double dist = to_c.norm();
  if (!(std::abs(inc) > 0 && dist > R + band + 0.1)) return spans;
  const double half = std::asin(std::min(1.0, (R + band) / dist));
  const double ac = std::atan2(to_c.y(), to_c.x());
  long k0 = static_cast<long>(std::floor((ac - half - s.ray0) / inc));
  long k1 = static_cast<long>(std::ceil((ac + half - s.ray0) / inc));
  if (k1 < k0) std::swap(k0, k1);
  const long n = static_cast<long>(s.scan.count);
  if (k1 - k0 >= n) return spans;
  if (s.is360) {
    const long full = s.full;
    const long a0 = ((k0 % full) + full) % full, a1 = a0 + (k1 - k0);
    spans[0] = pointsOfRays(s.points, a0, std::min(a1, n - 1));
    if (a1 >= full) spans[1] = pointsOfRays(s.points, 0, a1 - full);
  } else if (k1 >= 0 && k0 < n) {
    spans[0] = pointsOfRays(s.points, std::max(0L, k0), std::min(k1, n - 1));
  } else {
    spans[0] = {0, 0};
  }
  return spans;
}

struct PointSupport {
  double support = 0.0;  ///< weight of the inliers
  double misfit = 0.0;   ///< weight of the points just off the template
};

/// The points near the template at `h`: inliers (into sc's counts and extents) and misfits;
/// with `gather`, the points within fit_gate appended to it.
PointSupport pointSupport(const ScoringScan& s, const Pose2& h, const std::array<double, 3>& side,
                          std::vector<Vec2>* gather, HypothesisScore& sc) {
  const DetectorConfig& cfg = s.cfg;
  const auto& P = s.points.xy;
  const Vec2 c = h.position();
  const double ch = std::cos(h.psi), sh = std::sin(h.psi);
  const double gate = cfg.fit_gate;
  std::array<double, 3> lo{1e18, 1e18, 1e18}, hi{-1e18, -1e18, -1e18};
  const double band = std::max(gate, s.misfit_band);
  const double reach2 = (s.radius + band) * (s.radius + band);
  PointSupport out;
  for (const auto& [i_begin, i_end] : pointSpansNear(s, c, band)) {
    for (std::size_t i = i_begin; i < i_end; ++i) {
      const Vec2 dp = P[i] - c;
      if (dp.squaredNorm() > reach2) continue;
      const double qx = ch * dp.x() + sh * dp.y(), qy = -sh * dp.x() + ch * dp.y();
      int k = 0;
      const double r = std::abs(detail::templateFaceResidual(cfg.dock, side, qx, qy, &k));
      if (gather && r < gate) gather->push_back(P[i]);
      if (r < cfg.inlier_threshold) {
        ++sc.inliers;
        out.support += s.weight[i];
        const auto ki = static_cast<std::size_t>(k);
        ++sc.wall_points[ki];
        const double along = k == 2 ? qy : qx;
        lo[ki] = std::min(lo[ki], along);
        hi[ki] = std::max(hi[ki], along);
      } else if (r < s.misfit_band) {
        out.misfit += s.weight[i];
      }
    }
  }
  for (std::size_t k = 0; k < 3; ++k) sc.wall_extent[k] = std::max(0.0, hi[k] - lo[k]);
  return out;
}

/// The faces the sensor sees (t/2 off the centre lines), indexed by WallRole: at a grazing angle
/// the difference is metres of range.
std::array<Segment, 3> visibleFaces(const DockTemplate& tpl, const Pose2& h, const std::array<double, 3>& side) {
  std::array<Segment, 3> segs;
  const double ht = 0.5 * tpl.wall_thickness, hl = 0.5 * tpl.side_length, hb = tpl.half_width + ht;
  const double yl = tpl.half_width + side[0] * ht, yr = -tpl.half_width + side[1] * ht, xb = tpl.back_offset + side[2] * ht;
  segs[0] = {h.toParent({-hl, yl}), h.toParent({hl, yl})};
  segs[1] = {h.toParent({-hl, yr}), h.toParent({hl, yr})};
  segs[2] = {h.toParent({xb, -hb}), h.toParent({xb, hb})};
  return segs;
}

/// Free space: rays that should hit the template at `h` but return from well beyond it, in metres
/// of predicted wall; fills sc's expected visibility, predicted rays and violations.
double freeSpaceViolation(const ScoringScan& s, const Pose2& h, const std::array<double, 3>& side, bool grazing,
                          HypothesisScore& sc) {
  const DetectorConfig& cfg = s.cfg;
  const ScanView& scan = s.scan;
  const Vec2 c = h.position(), sensor = s.sensor;
  const double ch = std::cos(h.psi), sh = std::sin(h.psi);
  const double R = s.radius, inc = s.inc;
  const std::array<Segment, 3> segs = visibleFaces(cfg.dock, h, side);
  std::array<Vec2, 3> seg_dir;
  for (std::size_t sk = 0; sk < 3; ++sk) seg_dir[sk] = (segs[sk].b - segs[sk].a).normalized();
  const std::array<RayTarget, 3> targets{RayTarget(segs[0], sensor), RayTarget(segs[1], sensor), RayTarget(segs[2], sensor)};
  std::array<double, 3> elo{1e18, 1e18, 1e18}, ehi{-1e18, -1e18, -1e18};
  const Vec2 to_c = c - sensor;
  const double dist = to_c.norm();
  double a_lo = 0.0, a_hi = 2.0 * kPi;
  if (dist > R + 0.1) {
    const double half = std::asin(std::min(1.0, R / dist));
    const double ac = std::atan2(to_c.y(), to_c.x());
    a_lo = ac - half;
    a_hi = ac + half;
  }
  long k0 = static_cast<long>(std::ceil((a_lo - s.ray0) / inc));
  long k1 = static_cast<long>(std::floor((a_hi - s.ray0) / inc));
  if (k1 < k0) std::swap(k0, k1);
  if (k1 - k0 > static_cast<long>(scan.count)) k1 = k0 + static_cast<long>(scan.count);
  double violated = 0.0;
  // The ray of k: k itself, or k modulo a full turn on a 360° scan (kept by steps, not divisions).
  long wrapped = s.is360 ? ((k0 % s.full) + s.full) % s.full : 0;
  for (long k = k0; k <= k1; ++k) {
    long idx = k;
    if (s.is360) {
      idx = wrapped;
      if (++wrapped == s.full) wrapped = 0;
    }
    if (idx < 0 || idx >= static_cast<long>(scan.count)) continue;
    const Vec2& d = s.ray_dir[static_cast<std::size_t>(idx)];
    double rp = std::numeric_limits<double>::infinity();
    double incidence = 0.0;  // |cos| between the ray and the normal of the wall it hits
    int hit = -1;
    for (int sk = 0; sk < 3; ++sk) {
      const double t = targets[static_cast<std::size_t>(sk)].hit(d);
      if (t < rp) {
        rp = t;
        hit = sk;
        const Vec2& e = seg_dir[static_cast<std::size_t>(sk)];
        incidence = std::abs(d.x() * e.y() - d.y() * e.x());
      }
    }
    if (!(rp < s.r_cap - cfg.free_space_margin)) continue;
    const double ro = scan.ranges[idx];
    const bool no_return = !std::isfinite(ro) || ro > s.r_cap;
    const bool beyond = no_return || ro > rp + cfg.free_space_margin;
    // Expected visibility: the wall should return this ray unless something nearer hides it.
    if (no_return || ro > rp - cfg.free_space_margin - 0.05 / std::max(incidence, 0.02)) {
      const auto hk = static_cast<std::size_t>(hit);
      ++sc.expected_points[hk];
      sc.expected_strong[hk] += incidence >= 0.25;
      const Vec2 dq = sensor + rp * d - c;
      const double along = hit == 2 ? -sh * dq.x() + ch * dq.y() : ch * dq.x() + sh * dq.y();
      elo[hk] = std::min(elo[hk], along);
      ehi[hk] = std::max(ehi[hk], along);
    }
    // Grazing rays predict ranges that a centimetre of pose error moves by metres: weak evidence,
    // used only for refined poses and only when the ray went far past the wall.
    const bool grazing_ray = incidence < 0.25;
    if (grazing_ray && (!grazing || incidence < 0.05)) continue;
    ++sc.predicted;
    if (grazing_ray ? (no_return || ro > rp + cfg.free_space_margin + 0.1 / incidence) : beyond) {
      ++sc.violations;
      violated += rp * s.dtheta;
    }
  }
  for (std::size_t k = 0; k < 3; ++k) sc.expected_extent[k] = std::max(0.0, ehi[k] - elo[k]);
  return violated;
}

}  // namespace

ScoringScan scoringScan(const ScanView& scan, const ScanPoints& points, const DetectorConfig& cfg,
                        ScoringBuffers& buffers) {
  const double ray0 = cfg.mount.psi + scan.angle_min;
  const double inc = scan.angle_increment;
  const long full = std::abs(inc) > 0 ? std::lround(2.0 * kPi / std::abs(inc)) : 0;
  if (buffers.ray_key[0] != ray0 || buffers.ray_key[1] != inc || buffers.ray_key[2] != static_cast<double>(scan.count)) {
    buffers.ray_dir.resize(scan.count);
    for (std::size_t i = 0; i < scan.count; ++i) {
      const double th = ray0 + static_cast<double>(i) * inc;
      buffers.ray_dir[i] = {std::cos(th), std::sin(th)};
    }
    buffers.ray_key[0] = ray0;
    buffers.ray_key[1] = inc;
    buffers.ray_key[2] = static_cast<double>(scan.count);
  }
  const Vec2 sensor = cfg.mount.position();
  // Each point and each ray counts by the length of wall it covers (range x angle step), so a
  // near object with many points does not outweigh the dock further away.
  const double dtheta = std::abs(inc) > 0 ? std::abs(inc) : 1e-3;
  const auto& P = points.xy;
  buffers.weight.resize(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) buffers.weight[i] = (P[i] - sensor).norm() * dtheta;
  return ScoringScan{
      .scan = scan,
      .points = points,
      .weight = buffers.weight,
      .ray_dir = buffers.ray_dir,
      .cfg = cfg,
      .sensor = sensor,
      .radius = cfg.dock.radius(),
      .ray0 = ray0,
      .inc = inc,
      .dtheta = dtheta,
      .r_cap = std::min(cfg.max_range, std::isnan(scan.range_max) ? cfg.max_range : scan.range_max),
      .misfit_band = 4.0 * cfg.inlier_threshold,
      .full = full,
      .is360 = full > 0 && static_cast<long>(scan.count) >= full,
  };
}

HypothesisScore scoreHypothesis(const ScoringScan& s, const Pose2& pose, bool grazing) {
  HypothesisScore sc;
  const auto side = detail::sensorSides(s.cfg.dock, pose.toLocal(s.sensor));
  const PointSupport pts = pointSupport(s, pose, side, nullptr, sc);
  const double violated = std::abs(s.inc) > 0 ? freeSpaceViolation(s, pose, side, grazing, sc) : 0.0;
  sc.value = pts.support - pts.misfit - 2.0 * violated;
  return sc;
}

void gatherFitPoints(const ScoringScan& s, const Pose2& pose, std::vector<Vec2>& out) {
  HypothesisScore unused;
  pointSupport(s, pose, detail::sensorSides(s.cfg.dock, pose.toLocal(s.sensor)), &out, unused);
}

std::vector<ScoredPose> rankHypotheses(const ScoringScan& s, const std::vector<Pose2>& poses) {
  std::vector<ScoredPose> scored;
  for (const Pose2& h : poses) scored.push_back({scoreHypothesis(s, h, false), h});
  std::sort(scored.begin(), scored.end(), [](const ScoredPose& a, const ScoredPose& b) { return a.score.value > b.score.value; });
  return scored;
}

}  // namespace berth::perception
