// The pieces of the slip finder (slip_finder.cpp) that the pier-tip search (pier_tip.cpp) shares:
// internal to berth_perception_lib, not installed.
#pragma once

#include "berth/perception/berth_survey.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace berth::perception::slip {

/// Extent of a face along the unit direction u (relative to `origin`).
struct Interval {
  double lo, hi;
};
inline Interval along(const Face& f, const Vec2& u, const Vec2& origin) {
  const double s = u.dot(f.a - origin), e = u.dot(f.b - origin);
  return {std::min(s, e), std::max(s, e)};
}

/// The sorted positions `at` cover [from, to] with no stretch longer than `hole` without one: a
/// wall goes on there, though its returns, seen at a grazing angle, fell into a run of their own
/// too short for a face.
inline bool covered(const std::vector<double>& at, double from, double to, double hole) {
  if (to < from) std::swap(from, to);
  double reached = from;
  for (auto it = std::lower_bound(at.begin(), at.end(), from - hole); it != at.end(); ++it) {
    if (*it > reached + hole) return false;
    reached = std::max(reached, *it);
    if (reached >= to) return true;
  }
  return reached + hole >= to;
}

/// What the scan's rays say about a point (vessel frame).
struct Sight {
  const ScanView& scan;
  Pose2 mount;
  const ScanPoints& points;
  /// Where along the line through `on` (direction u) the returns within `tol` of it lie, sorted.
  std::vector<double> alongLine(const Vec2& on, const Vec2& u, double tol) const {
    const Vec2 n(-u.y(), u.x());
    std::vector<double> at;
    for (const Vec2& q : points.xy) {
      const Vec2 d = q - on;
      if (std::abs(n.dot(d)) < tol) at.push_back(u.dot(d));
    }
    std::sort(at.begin(), at.end());
    return at;
  }
  /// The ray towards `p`, -1 outside the scan.
  long rayToward(const Vec2& p) const { return rayOf(mount.toLocal(p)); }
  /// The ray towards `p` returned from well before it: something nearer hides `p`.
  bool hidden(const Vec2& p) const {
    const Vec2 l = mount.toLocal(p);
    const long i = rayOf(l);
    if (i < 0) return false;
    const double r = scan.ranges[static_cast<std::size_t>(i)];
    return std::isfinite(r) && r >= scan.range_min && r < l.norm() - 0.3;
  }
  /// The ray along `l` (sensor frame), -1 outside the scan.
  long rayOf(const Vec2& l) const {
    if (!(scan.angle_increment > 0.0) || scan.count == 0) return -1;
    const double full = 2.0 * 3.14159265358979323846;
    double k = (std::atan2(l.y(), l.x()) - scan.angle_min) / scan.angle_increment;
    const double per_turn = full / scan.angle_increment;
    if (k < -0.5) k += per_turn;
    long i = std::lround(k);
    // A full turn's last half step rounds up to count: that is ray 0 again.
    if (i == static_cast<long>(scan.count) && std::lround(per_turn) == i) i = 0;
    return i >= 0 && i < static_cast<long>(scan.count) ? i : -1;
  }
  /// The return of ray i among `points` (in ray order), if it is one.
  const Vec2* returnOf(long i) const {
    const auto it = std::lower_bound(points.ray.begin(), points.ray.end(), static_cast<std::uint32_t>(std::max(i, 0L)));
    return i >= 0 && it != points.ray.end() && *it == static_cast<std::uint32_t>(i) ? &points.xy[static_cast<std::size_t>(it - points.ray.begin())] : nullptr;
  }
};

/// Two side-wall faces in the frame of the first: n points from A to B, offset along it.
struct SidePair {
  const Face* A;
  const Face* B;
  Vec2 u, n, origin;  ///< along the walls, across them (A -> B), A's mid
  double offset;      ///< B's line from A's (m)
  double clear;       ///< between the inner faces (m)
  double axis;        ///< the mid-line's offset from A's face (m)
  bool inner[2];      ///< [A, B]: the face in view is the wall's inner one (towards the other)
  Interval ia, ib;
  bool hidden[2][2];  ///< [A, B][lo, hi]: that end may go on behind something nearer
  /// Per wall, the positions along its face's line of the returns on it (Sight::alongLine), found
  /// when a back wall first asks.
  mutable std::optional<std::vector<double>> on_line[2];
};

inline bool parallel(const Face& f, const Face& g, double tol) {
  return std::abs(f.line.direction().dot(g.line.direction())) >= std::cos(tol);
}

inline double clearMin(const SurveyConfig& c) { return 2.0 * c.size.min_half_width - c.wall_thickness; }
inline double clearMax(const SurveyConfig& c) { return 2.0 * c.size.max_half_width - c.wall_thickness; }

/// The back wall of a side pair that no face of its own closes (pier_tip.cpp).
std::optional<Face> backFromReturns(const SidePair& s, double sh, const Sight& sight, const SurveyConfig& cfg);

/// The other side wall of a slip seen end-on, where its tip alone shows: across from side face A
/// (on the side `side` of its line) along the back wall C, which A reaches, the first rays towards
/// C that return from well before it, clearMin or more from A, cast by returns no wider across
/// than a pier's end (2 wall_thickness + 0.2 m) with C's returns going on past them. Returns a face on the
/// pier's inner side, wall_thickness / 2 from the middle of its tip (a guess: the slip is not
/// measured), from its tip to C.
std::optional<Face> pierSeenEndOn(const Face& A, const Face& C, double side, const Sight& sight, const SurveyConfig& cfg);

/// A pier seen end-on between the pair's walls, across the back C, a slip's width or more from
/// one of them: the pair is two slips (or a slip and a boat), not one. Pier 5 and the side of the
/// boat in S4 made one, 4 m wide, with pier 4 end-on between them.
bool tipBetween(const SidePair& s, const Face& C, const Sight& sight, const SurveyConfig& cfg);

}  // namespace berth::perception::slip
