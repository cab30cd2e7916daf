// Planar geometry shared by every part of Berth: poses, angle wrapping, frame transforms,
// segments and the vessel footprint. One concept, one place — nothing else re-implements these.
//
// Frames (see docs/interfaces.md): world `map` is x east, y north, yaw counter-clockwise from +x;
// the body frame `base_link` is x forward (surge), y left (sway).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace berth {

using Vec2 = Eigen::Vector2d;

/// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

inline double degToRad(double d) { return d * std::numbers::pi / 180.0; }
inline double radToDeg(double r) { return r * 180.0 / std::numbers::pi; }

/// A planar pose: position (m) and heading psi (rad) in some parent frame.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double psi = 0.0;

  Vec2 position() const { return {x, y}; }
  /// All three components finite (no NaN or infinity).
  bool finite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(psi); }
  /// A point given in this pose's frame, expressed in the parent frame (eq. 17-18).
  Vec2 toParent(const Vec2& local) const {
    const double c = std::cos(psi), s = std::sin(psi);
    return {x + c * local.x() - s * local.y(), y + s * local.x() + c * local.y()};
  }
  /// A point given in the parent frame, expressed in this pose's frame.
  Vec2 toLocal(const Vec2& parent) const {
    const double c = std::cos(psi), s = std::sin(psi);
    const double dx = parent.x() - x, dy = parent.y() - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  /// Composition: `child` given in this frame, returned in the parent frame.
  Pose2 compose(const Pose2& child) const {
    const Vec2 p = toParent(child.position());
    return {p.x(), p.y(), wrapAngle(psi + child.psi)};
  }
  /// The inverse transform (parent expressed in this frame).
  Pose2 inverse() const {
    const Vec2 p = toLocal({0.0, 0.0});
    return {p.x(), p.y(), wrapAngle(-psi)};
  }
};

/// A line segment from a to b.
struct Segment {
  Vec2 a = Vec2::Zero();
  Vec2 b = Vec2::Zero();

  double length() const { return (b - a).norm(); }
  Vec2 midpoint() const { return 0.5 * (a + b); }
  /// Closest point of the segment to p.
  Vec2 closestPoint(const Vec2& p) const {
    const Vec2 d = b - a;
    const double len2 = d.squaredNorm();
    if (len2 <= 0.0) return a;
    const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
    return a + t * d;
  }
  double distanceTo(const Vec2& p) const { return (p - closestPoint(p)).norm(); }
  /// Range t > 0 along the ray o + t d (d a unit vector) to this segment, or +inf (RayTarget).
  double rayHit(const Vec2& o, const Vec2& d) const;
};

/// A segment as rays from one origin see it: what depends on the segment and the origin only is
/// computed once, for many rays (a template's faces against a scan's rays).
struct RayTarget {
  Vec2 e, w;               ///< the segment's vector b - a; from the origin to a
  double w_cross_e = 0.0;

  RayTarget(const Segment& seg, const Vec2& o) : e(seg.b - seg.a), w(seg.a - o), w_cross_e(w.x() * e.y() - w.y() * e.x()) {}
  /// Range t > 0 along the ray o + t d (d a unit vector) to the segment, or +inf.
  double hit(const Vec2& d) const {
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) return std::numeric_limits<double>::infinity();
    const double t = w_cross_e / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (t <= 0.0 || u < 0.0 || u > 1.0) return std::numeric_limits<double>::infinity();
    return t;
  }
};

inline double Segment::rayHit(const Vec2& o, const Vec2& d) const { return RayTarget(*this, o).hit(d); }

/// The vessel's rectangular hull footprint, centred on base_link.
struct Footprint {
  double length = 1.5;  ///< along body x (m)
  double beam = 1.0;    ///< along body y (m)

  /// Corners in the body frame: bow-left, bow-right, stern-right, stern-left.
  std::array<Vec2, 4> bodyCorners() const {
    const double hl = 0.5 * length, hb = 0.5 * beam;
    return {Vec2{hl, hb}, Vec2{hl, -hb}, Vec2{-hl, -hb}, Vec2{-hl, hb}};
  }
  /// Corners in the parent frame of `pose`.
  std::array<Vec2, 4> corners(const Pose2& pose) const {
    auto c = bodyCorners();
    for (auto& p : c) p = pose.toParent(p);
    return c;
  }
};

}  // namespace berth
