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
/// The dock whose back wall is `back` and one side wall `side`, meeting at a corner; false when a
/// wall is too long for its role.
Vec2 cornerOf(const FoundWall& wi, const FoundWall& wj) {
  const Vec2 ni = wi.line.normal(), nj = wj.line.normal();
  Eigen::Matrix2d A;
  A << ni.transpose(), nj.transpose();
  return A.inverse() * Vec2(wi.line.d, wj.line.d);
}

bool cornerPose(const FoundWall& back, const FoundWall& side, const Vec2& corner, const DockTemplate& tpl, Pose2& out) {
  if (back.length() > 2.0 * tpl.half_width + tpl.wall_thickness + 0.6 || side.length() > tpl.side_length + 0.6) {
    return false;
  }
  Vec2 us = side.line.direction();
  if (us.dot(side.mid() - corner) < 0) us = -us;
  Vec2 ub = back.line.direction();
  if (ub.dot(back.mid() - corner) < 0) ub = -ub;
  const Vec2 dir = -us;
  const Vec2 left = rot90(dir);
  const double s = ub.dot(left) > 0 ? -1.0 : 1.0;
  out = poseAt(corner - tpl.back_offset * dir - s * tpl.half_width * left, dir);
  return true;
}

void cornerPair(const FoundWall& wi, const FoundWall& wj, const DockTemplate& tpl, std::vector<Pose2>& out) {
  const Vec2 corner = cornerOf(wi, wj);
  Pose2 p;
  if (cornerPose(wi, wj, corner, tpl, p)) out.push_back(p);
  if (cornerPose(wj, wi, corner, tpl, p)) out.push_back(p);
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

std::vector<SizedHypothesis> sizedHypotheses(const std::vector<FoundWall>& walls, const DetectorConfig& cfg) {
  std::vector<SizedHypothesis> out;
  for (const Pose2& p : poseHypotheses(walls, cfg)) out.push_back({p, cfg.dock});
  const SizeBounds& b = cfg.size;
  const double t = cfg.dock.wall_thickness;
  const double cos_par = std::cos(cfg.parallel_tolerance), sin_perp = std::sin(cfg.parallel_tolerance);
  const auto clampW = [&](double w) { return std::clamp(w, b.min_half_width, b.max_half_width); };
  const auto clampL = [&](double l) { return std::clamp(l, b.min_side_length, b.max_side_length); };
  std::vector<Pose2> poses;
  for (std::size_t i = 0; i < walls.size(); ++i) {
    for (std::size_t j = i + 1; j < walls.size(); ++j) {
      const FoundWall &wi = walls[i], &wj = walls[j];
      const double cs = wi.line.direction().dot(wj.line.direction());
      if (std::abs(cs) > cos_par) {
        poses.clear();
        // Side walls of any width: the lines are faces, 2w - t (both inner) to 2w (one outer) apart.
        const double sep =
            0.5 * (std::abs(wi.line.signedDistance(wj.mid())) + std::abs(wj.line.signedDistance(wi.mid())));
        if (sep < 2.0 * b.min_half_width - t || sep > 2.0 * b.max_half_width + t) continue;
        const Vec2 u = (wi.line.direction() + (cs < 0 ? -1.0 : 1.0) * wj.line.direction()).normalized();
        const double lo = std::min({u.dot(wi.a), u.dot(wi.b), u.dot(wj.a), u.dot(wj.b)});
        const double hi = std::max({u.dot(wi.a), u.dot(wi.b), u.dot(wj.a), u.dot(wj.b)});
        DetectorConfig sized = cfg;
        sized.dock = resized(cfg.dock, clampW(0.5 * sep + 0.25 * t), clampL(hi - lo));
        sized.width_tolerance = t;
        sideWallPair(wi, wj, cs, sized, poses);
        for (const Pose2& p : poses) out.push_back({p, sized.dock});
      } else if (std::abs(cs) < sin_perp) {
        // A corner: either wall the back (its length the width), the other a side (its length the length).
        const Vec2 corner = cornerOf(wi, wj);
        for (int swap = 0; swap < 2; ++swap) {
          const FoundWall& back = swap ? wj : wi;
          const FoundWall& side = swap ? wi : wj;
          const DockTemplate tpl = resized(cfg.dock, clampW(0.5 * (back.length() - t)), clampL(side.length()));
          Pose2 p;
          if (cornerPose(back, side, corner, tpl, p)) out.push_back({p, tpl});
        }
      }
    }
  }
  return out;
}

bool samePose(const Pose2& a, const Pose2& b) {
  return (a.position() - b.position()).norm() < 0.3 && std::abs(wrapAngle(a.psi - b.psi)) < degToRad(10.0);
}

std::vector<Pose2> distinctPoses(const std::vector<Pose2>& poses) {
  std::vector<Pose2> uniq;
  for (const Pose2& h : poses) {
    bool dup = false;
    for (const Pose2& u : uniq) {
      if (samePose(h, u)) dup = true;
    }
    if (!dup) uniq.push_back(h);
  }
  return uniq;
}

}  // namespace berth::perception
