// Dock pose hypotheses from the walls of a candidate group.
#include "berth/perception/detector_stages.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace berth::perception {
namespace {

Vec2 rot90(const Vec2& v) { return {-v.y(), v.x()}; }

/// The dock centred at `c` with its axis along `dir`.
Pose2 poseAt(const Vec2& c, const Vec2& dir) { return {c.x(), c.y(), std::atan2(dir.y(), dir.x())}; }

/// A parallel pair 2w apart as the side walls: the axis between them, in both directions.
void sideWallPair(const FoundWall& wi, const FoundWall& wj, double cs, const DetectorConfig& cfg,
                  std::vector<Pose2>& out) {
  const Vec2 ui = wi.line.direction();
  Vec2 uj = wj.line.direction();
  if (cs < 0) uj = -uj;
  const double sep = 0.5 * (std::abs(wi.line.signedDistance(wj.mid())) + std::abs(wj.line.signedDistance(wi.mid())));
  if (std::abs(sep - 2.0 * cfg.dock.half_width) > cfg.width_tolerance) return;
  const Vec2 u = (ui + uj).normalized();
  const double lo = std::min({u.dot(wi.a), u.dot(wi.b), u.dot(wj.a), u.dot(wj.b)});
  const double hi = std::max({u.dot(wi.a), u.dot(wi.b), u.dot(wj.a), u.dot(wj.b)});
  const Vec2 n = rot90(u);
  const double lat = 0.5 * (n.dot(wi.mid()) + n.dot(wj.mid()));
  const Vec2 c = 0.5 * (lo + hi) * u + lat * n;
  out.push_back(poseAt(c, u));
  out.push_back(poseAt(c, -u));
}

/// A perpendicular pair as a back wall and a side wall meeting at a corner, either way round
/// (a wall too long for its role rejected).
void cornerPair(const FoundWall& wi, const FoundWall& wj, const DockTemplate& tpl, std::vector<Pose2>& out) {
  const double L = tpl.side_length, W = 2.0 * tpl.half_width;
  const Vec2 ni = wi.line.normal(), nj = wj.line.normal();
  Eigen::Matrix2d A;
  A << ni.transpose(), nj.transpose();
  const Vec2 corner = A.inverse() * Vec2(wi.line.d, wj.line.d);
  for (int swap = 0; swap < 2; ++swap) {
    const FoundWall& back = swap ? wj : wi;
    const FoundWall& side = swap ? wi : wj;
    if (back.length() > W + tpl.wall_thickness + 0.6 || side.length() > L + 0.6) continue;
    Vec2 us = side.line.direction();
    if (us.dot(side.mid() - corner) < 0) us = -us;
    Vec2 ub = back.line.direction();
    if (ub.dot(back.mid() - corner) < 0) ub = -ub;
    const Vec2 dir = -us;
    const Vec2 left = rot90(dir);
    const double s = ub.dot(left) > 0 ? -1.0 : 1.0;
    out.push_back(poseAt(corner - tpl.back_offset * dir - s * tpl.half_width * left, dir));
  }
}

/// Every role a lone wall short enough for it could play: back wall (open face either side), or
/// a side wall (either direction, dock on either side).
void loneWallRoles(const FoundWall& f, const DockTemplate& tpl, std::vector<Pose2>& out) {
  const double L = tpl.side_length, W = 2.0 * tpl.half_width, b = tpl.back_offset;
  const Vec2 u = f.line.direction(), n = f.line.normal();
  if (f.length() <= W + tpl.wall_thickness + 0.6) {
    out.push_back(poseAt(f.mid() - b * n, n));
    out.push_back(poseAt(f.mid() + b * n, -n));
  }
  if (f.length() <= L + 0.6) {
    for (double sd : {1.0, -1.0}) {
      for (double sl : {1.0, -1.0}) {
        const Vec2 dir = sd * u;
        out.push_back(poseAt(f.mid() - sl * tpl.half_width * rot90(dir), dir));
      }
    }
  }
}

}  // namespace

std::vector<Pose2> poseHypotheses(const std::vector<FoundWall>& walls, const DetectorConfig& cfg) {
  std::vector<Pose2> out;
  const double cos_par = std::cos(cfg.parallel_tolerance), sin_perp = std::sin(cfg.parallel_tolerance);
  for (std::size_t i = 0; i < walls.size(); ++i) {
    for (std::size_t j = i + 1; j < walls.size(); ++j) {
      const double cs = walls[i].line.direction().dot(walls[j].line.direction());
      if (std::abs(cs) > cos_par) {
        sideWallPair(walls[i], walls[j], cs, cfg, out);
      } else if (std::abs(cs) < sin_perp) {
        cornerPair(walls[i], walls[j], cfg.dock, out);
      }
    }
  }
  // No usable pair: the scoring and the fit decide between the roles of one wall.
  for (std::size_t i = 0; out.empty() && i < walls.size(); ++i) loneWallRoles(walls[i], cfg.dock, out);
  return out;
}

std::vector<Pose2> distinctPoses(const std::vector<Pose2>& poses) {
  std::vector<Pose2> uniq;
  for (const Pose2& h : poses) {
    bool dup = false;
    for (const Pose2& u : uniq) {
      if ((h.position() - u.position()).norm() < 0.3 && std::abs(wrapAngle(h.psi - u.psi)) < degToRad(10.0)) dup = true;
    }
    if (!dup) uniq.push_back(h);
  }
  return uniq;
}

}  // namespace berth::perception
