// findSlips: the slips a scan's wall faces make (berth_survey.hpp).
#include "berth/perception/berth_survey.hpp"

#include "berth/perception/detector_stages.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace berth::perception {
namespace {

/// Extent of a face along the unit direction u (relative to `origin`).
struct Interval {
  double lo, hi;
};
Interval along(const Face& f, const Vec2& u, const Vec2& origin) {
  const double s = u.dot(f.a - origin), e = u.dot(f.b - origin);
  return {std::min(s, e), std::max(s, e)};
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
  long rayToward(const Vec2& p) const {
    const Vec2 l = mount.toLocal(p);
    if (!(scan.angle_increment > 0.0) || scan.count == 0) return -1;
    const double full = 2.0 * 3.14159265358979323846;
    double k = (std::atan2(l.y(), l.x()) - scan.angle_min) / scan.angle_increment;
    const double per_turn = full / scan.angle_increment;
    if (k < -0.5) k += per_turn;
    const long i = std::lround(k);
    return i >= 0 && i < static_cast<long>(scan.count) ? i : -1;
  }
  /// The ray towards `p` returned from well before it: something nearer hides `p`.
  bool hidden(const Vec2& p) const {
    const long i = rayToward(p);
    if (i < 0) return false;
    const double r = scan.ranges[static_cast<std::size_t>(i)];
    return std::isfinite(r) && r >= scan.range_min && r < mount.toLocal(p).norm() - 0.3;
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
  bool inner;         ///< both faces are the walls' inner ones
  Interval ia, ib;
  bool hidden[2][2];  ///< [A, B][lo, hi]: that end may go on behind something nearer
  /// Per wall, the positions along its face's line of the returns on it (Sight::alongLine), found
  /// when a back wall first asks.
  mutable std::optional<std::vector<double>> on_line[2];
};

/// The sorted positions `at` cover [from, to] with no stretch longer than `hole` without one: a
/// wall goes on there, though its returns, seen at a grazing angle, fell into a run of their own
/// too short for a face.
bool covered(const std::vector<double>& at, double from, double to, double hole) {
  if (to < from) std::swap(from, to);
  double reached = from;
  for (auto it = std::lower_bound(at.begin(), at.end(), from - hole); it != at.end(); ++it) {
    if (*it > reached + hole) return false;
    reached = std::max(reached, *it);
    if (reached >= to) return true;
  }
  return reached + hole >= to;
}

bool parallel(const Face& f, const Face& g, double tol) {
  return std::abs(f.line.direction().dot(g.line.direction())) >= std::cos(tol);
}

double clearMin(const SurveyConfig& c) { return 2.0 * c.size.min_half_width - c.wall_thickness; }
double clearMax(const SurveyConfig& c) { return 2.0 * c.size.max_half_width - c.wall_thickness; }

std::optional<SidePair> sidePair(const Face& A, const Face& B, const Sight& sight, const SurveyConfig& cfg) {
  if (!parallel(A, B, cfg.parallel_tolerance)) return std::nullopt;
  SidePair s{&A, &B, A.line.direction(), A.line.normal(), A.mid(), A.line.signedDistance(B.mid()), 0, 0, false, {}, {}, {}, {}};
  if (s.offset < 0.0) s.n = -s.n, s.offset = -s.offset;
  const double t = cfg.wall_thickness;
  const bool a_inner = A.toward_sensor.dot(s.n) > 0.0, b_inner = B.toward_sensor.dot(s.n) < 0.0;
  s.clear = s.offset - (a_inner ? 0.0 : t) - (b_inner ? 0.0 : t);
  if (s.clear < clearMin(cfg) || s.clear > clearMax(cfg)) return std::nullopt;
  s.axis = (a_inner ? 0.0 : t) + 0.5 * s.clear;
  s.inner = a_inner && b_inner;
  s.ia = along(A, s.u, s.origin);
  s.ib = along(B, s.u, s.origin);
  if (std::min(s.ia.hi, s.ib.hi) - std::max(s.ia.lo, s.ib.lo) < cfg.min_overlap) return std::nullopt;
  const Interval* iv[2] = {&s.ia, &s.ib};
  for (int w = 0; w < 2; ++w) {
    const Vec2 on = s.origin + (w == 0 ? 0.0 : s.offset) * s.n;
    s.hidden[w][0] = sight.hidden(on + (iv[w]->lo - 0.4) * s.u);
    s.hidden[w][1] = sight.hidden(on + (iv[w]->hi + 0.4) * s.u);
  }
  return s;
}

/// A moored boat's side: a face along `u` with a face across `u` at one of its ends (within
/// boat_corner_reach: at the grazing angle a boat's side is seen at, the range noise spreads its
/// last returns that far past its corner) that runs on away from the sensor, behind it, for longer
/// than a pier is thick (3 wall_thickness, 0.6 m at least): the boat's end, seen round the corner.
/// A pier's face meets the quay at its end too, but the quay runs on towards the sensor, into the
/// slip it looks into.
bool boatSide(const Face& D, const std::vector<Face>& faces, const Vec2& u, const SurveyConfig& cfg) {
  const double min_end = std::max(0.6, 3.0 * cfg.wall_thickness);
  for (const Face& E : faces) {
    if (&E == &D || E.length() < min_end) continue;
    if (std::abs(E.line.direction().dot(u)) > std::sin(cfg.parallel_tolerance)) continue;
    for (const auto& [near, far] : {std::pair{E.a, E.b}, std::pair{E.b, E.a}}) {
      // At D's end, or on its line up to boat_corner_beyond past it (the side's last returns near
      // the corner lost to the grazing angle).
      const double off_line = std::abs(D.line.signedDistance(near));
      const Vec2 dd = D.line.direction();
      const double beyond = std::max(dd.dot(D.a - near), dd.dot(near - D.b));
      const bool at_end = (near - D.a).norm() < cfg.boat_corner_reach || (near - D.b).norm() < cfg.boat_corner_reach;
      if (!at_end && !(off_line < cfg.boat_corner_off_line && beyond > 0.0 && beyond < cfg.boat_corner_beyond)) continue;
      if ((far - near).dot(D.toward_sensor) < -min_end) return true;
    }
  }
  return false;
}

/// A third face parallel to the pair, between them and along them, that makes a slip with
/// either: then the pair is two slips (or more), not one. A moored boat's side does not split it.
bool splitByAnother(const SidePair& s, const std::vector<Face>& faces, const SurveyConfig& cfg) {
  for (const Face& D : faces) {
    if (&D == s.A || &D == s.B || !parallel(D, *s.A, cfg.parallel_tolerance) || boatSide(D, faces, s.u, cfg)) continue;
    const double off = s.n.dot(D.mid() - s.origin);
    if (off < 0.3 || off > s.offset - 0.3) continue;
    const Interval id = along(D, s.u, s.origin);
    if (std::min(id.hi, std::max(s.ia.hi, s.ib.hi)) - std::max(id.lo, std::min(s.ia.lo, s.ib.lo)) < cfg.min_overlap)
      continue;
    const auto fits = [&](double w) { return w >= clearMin(cfg) && w <= clearMax(cfg) + 2.0 * cfg.wall_thickness; };
    if (fits(off) || fits(s.offset - off)) return true;
  }
  return false;
}

const std::vector<double>& returnsOn(const SidePair& s, int w, const Vec2& on, const Sight& sight, const SurveyConfig& cfg) {
  auto& r = s.on_line[w];
  if (!r) r = sight.alongLine(on, s.u, cfg.inlier_threshold);
  return *r;
}

/// The back wall of a side pair: a face across the mid-line at both walls' far ends, showing over
/// part of the width. Returns the slip without its occupancy.
std::optional<SlipObservation> closeSlip(const SidePair& s, const Face& C, const Sight& sight, const SurveyConfig& cfg) {
  // A short piece of the back (between a moored boat and a pier) has a noisy direction: up to
  // twice the tolerance, and then its place along the slip is its middle's, not where its line
  // meets the mid-line.
  const double tilt = std::abs(C.line.direction().dot(s.u));
  if (&C == s.A || &C == s.B || tilt > std::sin(2.0 * cfg.parallel_tolerance)) return std::nullopt;
  const Vec2 p0 = s.origin + s.axis * s.n;
  const Vec2 nc = C.line.normal();
  if (std::abs(nc.dot(s.u)) < 1e-6) return std::nullopt;
  const double tau = tilt > std::sin(cfg.parallel_tolerance) ? s.u.dot(C.mid() - p0)
                                                             : (C.line.d - nc.dot(p0)) / nc.dot(s.u);  // C meets the mid-line at p0 + tau u
  const double la = s.n.dot(C.a - p0), lb = s.n.dot(C.b - p0);
  const double cover = std::min(std::max(la, lb), 0.5 * s.clear - 0.1) - std::max(std::min(la, lb), -0.5 * s.clear + 0.1);
  if (cover < cfg.min_back_cover) return std::nullopt;
  const double t = cfg.wall_thickness, tc = cfg.template_thickness;
  for (const double sh : {1.0, -1.0}) {  // the back at +u or at -u
    const int near = sh > 0 ? 0 : 1;
    const double f[2] = {sh > 0 ? s.ia.hi : s.ia.lo, sh > 0 ? s.ib.hi : s.ib.lo};
    // The open ends where the walls' returns end (Face::end_lo, end_hi), in the pair's frame.
    const auto end = [&](const Face& F) {
      const Vec2 d = F.line.direction();
      const double k = d.dot(s.u) > 0 ? 1.0 : -1.0, foot = s.u.dot(F.line.d * F.line.normal() - s.origin);
      return foot + k * ((k > 0) == (sh > 0) ? F.end_lo : F.end_hi);
    };
    const double n[2] = {end(*s.A), end(*s.B)};
    // Each side wall reaches the back (its returns may run on into the corner), or the rays
    // towards the rest of it, short of the back, return from something nearer.
    const auto reaches = [&](int w) {
      const double gap = sh * (tau - f[w]);
      if (gap >= -0.4 && gap <= cfg.back_gap) return true;
      const Vec2 on = s.origin + (w == 0 ? 0.0 : s.offset) * s.n;
      if (gap <= cfg.back_gap) return false;
      return sight.hidden(on + (f[w] + sh * std::min(0.4, gap - 0.1)) * s.u) ||
             (gap < cfg.max_bridge && covered(returnsOn(s, w, on, sight, cfg), f[w], tau - sh * cfg.back_gap, cfg.bridge_hole));
    };
    if (!reaches(0) || !reaches(1)) continue;
    const Vec2 h = sh * s.u;
    const bool back_inner = C.toward_sensor.dot(h) < 0.0;
    const double tau_in = tau - (back_inner ? 0.0 : sh * t);
    // The slip is as long as both side walls: the open end is the nearer of their visible ends
    // (with both hidden, the farther one seen: the length is then a lower bound).
    const bool seen[2] = {!s.hidden[0][near], !s.hidden[1][near]};
    const auto nearer = [&](double a, double b) { return sh > 0 ? std::max(a, b) : std::min(a, b); };
    const auto farther = [&](double a, double b) { return sh > 0 ? std::min(a, b) : std::max(a, b); };
    const double open = seen[0] && seen[1] ? nearer(n[0], n[1]) : seen[0] ? n[0] : seen[1] ? n[1] : farther(n[0], n[1]);
    SlipObservation o;
    o.length = sh * (tau_in - open);
    if (o.length < cfg.size.min_side_length || o.length > cfg.size.max_side_length) continue;
    o.clear_width = s.clear;
    o.inner_faces = s.inner && back_inner && (seen[0] || seen[1]);
    const Vec2 c = p0 + tau_in * s.u - (0.5 * o.length - 0.5 * tc) * h;
    o.pose = {c.x(), c.y(), std::atan2(h.y(), h.x())};
    const Vec2 left(-h.y(), h.x());
    const double back = 0.5 * o.length - 0.5 * tc, front = -0.5 * o.length - 0.5 * tc, hw = 0.5 * s.clear;
    const auto at = [&](double x, double y) -> Vec2 { return c + x * h + y * left; };
    o.faces = {Segment{at(front, hw), at(back, hw)}, Segment{at(front, -hw), at(back, -hw)},
               Segment{at(back, -hw), at(back, hw)}};
    o.wall_points = s.A->count + s.B->count + C.count;
    o.rms = std::max({s.A->rms, s.B->rms, C.rms});
    return o;
  }
  return std::nullopt;
}

/// The back wall of a side pair that no face of its own closes: the returns across the pair's far
/// ends (at +u for sh = 1), fitted as one face. The piece of the back that shows between the
/// walls may be too short for a face, or its returns may have run into a side wall's.
std::optional<Face> backFromReturns(const SidePair& s, double sh, const Sight& sight, const SurveyConfig& cfg) {
  const double far = sh > 0 ? std::max(s.ia.hi, s.ib.hi) : std::min(s.ia.lo, s.ib.lo);
  std::vector<Vec2> near_back;
  for (const Vec2& q : sight.points.xy) {
    const Vec2 d = q - s.origin;
    const double x = s.u.dot(d), y = s.n.dot(d);
    const double clear_of = 0.5 * cfg.inlier_threshold;  // the side walls' own returns
    if (std::abs(x - far) < cfg.back_search && y > clear_of && y < s.offset - clear_of) near_back.push_back(q);
  }
  auto back = fitFace(near_back, sight.mount.position(), cfg, cfg.min_back_points, cfg.min_back_cover);
  // Seen from inside the slip, through its open end: returns across an open end seen from outside
  // (a moored boat's stern, a pier's tip) are no back.
  if (back && back->toward_sensor.dot(sh * s.u) >= 0.0) return std::nullopt;
  return back;
}

/// The other side wall of a slip seen end-on, where its tip alone shows: across from side face A
/// (on the side `side` of its line) along the back wall C, which A reaches, the first rays towards
/// C that return from well before it, clearMin or more from A, cast by returns no wider across
/// than a pier's end (2 wall_thickness) with C's returns going on past them. Returns a face on the
/// pier's inner side, wall_thickness / 2 from the middle of its tip (a guess: the slip is not
/// measured), from its tip to C.
std::optional<Face> pierSeenEndOn(const Face& A, const Face& C, double side, const Sight& sight, const SurveyConfig& cfg) {
  const Vec2 u = A.line.direction(), n = side * A.line.normal(), o = A.mid();
  const Vec2 dc = C.line.direction();
  if (&A == &C || std::abs(dc.dot(n)) < std::cos(cfg.parallel_tolerance)) return std::nullopt;
  const double xc = (C.line.d - C.line.normal().dot(o)) / C.line.normal().dot(u);  // C meets A's line at o + xc u
  const Interval ia = along(A, u, o);
  const double sh = xc > 0.0 ? 1.0 : -1.0;
  if (std::abs(xc - (sh > 0.0 ? ia.hi : ia.lo)) > cfg.back_search) return std::nullopt;
  const auto onC = [&](double y) -> Vec2 { return o + xc * u + (y / dc.dot(n)) * dc; };
  const Interval ic = along(C, n, o);
  const double step = 0.04, y_max = clearMax(cfg) + 2.0 * cfg.wall_thickness;
  double y = 0.3;
  while (y < y_max && !sight.hidden(onC(y))) y += step;
  if (y > ic.hi + 0.3) return std::nullopt;  // C's returns stop short of it: no shadow cast on C
  if (y < clearMin(cfg) || y >= y_max) return std::nullopt;  // nothing across the back, or a boat's shadow
  std::vector<double> tip_x, tip_y;
  const double shadow_max = y + 2.0 * cfg.wall_thickness + 0.4;
  for (; y < shadow_max && sight.hidden(onC(y)); y += step) {
    if (const Vec2* q = sight.returnOf(sight.rayToward(onC(y)))) {
      tip_x.push_back(u.dot(*q - o));
      tip_y.push_back(n.dot(*q - o));
    }
  }
  if (tip_y.size() < 3 || y >= shadow_max) return std::nullopt;  // wider than a pier: a boat, a quay
  const auto [y_lo, y_hi] = std::minmax_element(tip_y.begin(), tip_y.end());
  if (*y_hi - *y_lo > 2.0 * cfg.wall_thickness + 0.2) return std::nullopt;
  // The tip's returns lie together along the pier too (the range noise apart); spread along it,
  // they are a pier's face seen at a grazing angle (a face of its own, or no slip).
  std::sort(tip_x.begin(), tip_x.end());
  const std::size_t k = tip_x.size() / 10;
  if (tip_x[tip_x.size() - 1 - k] - tip_x[k] > 2.0 * cfg.wall_thickness + 0.2) return std::nullopt;
  const double x_tip = tip_x[tip_x.size() / 2], len = sh * (xc - x_tip);
  if (len < cfg.size.min_side_length || len > cfg.size.max_side_length) return std::nullopt;
  const double y_in = 0.5 * (*y_lo + *y_hi) - 0.5 * cfg.wall_thickness;
  Face B;
  B.line = Line2::throughPoint(o + y_in * n, u);
  const Vec2 d = B.line.direction(), p0 = o + y_in * n + x_tip * u, p1 = o + y_in * n + xc * u;
  B.a = d.dot(p0) < d.dot(p1) ? p0 : p1;
  B.b = d.dot(p0) < d.dot(p1) ? p1 : p0;
  B.end_lo = d.dot(B.a);
  B.end_hi = d.dot(B.b);
  B.count = static_cast<int>(tip_y.size());
  B.toward_sensor = -n;  // its inner face, towards A
  B.rms = cfg.inlier_threshold;
  return B;
}

/// A wall along the inside of the slip that runs to its back or out of its open face: a pier
/// between two slips (the pair is the outer walls of both), not a moored boat (which lies in it;
/// its side may seem to reach the back where the range noise closes the gap to the quay, but a
/// boat's end, wider than a pier, meets it at the front).
bool pierInside(const SlipObservation& o, const std::vector<Face>& faces, const SurveyConfig& cfg) {
  const double back = 0.5 * o.length - 0.5 * cfg.template_thickness;
  for (const Face& D : faces) {
    const Vec2 a = o.pose.toLocal(D.a), b = o.pose.toLocal(D.b);
    if (std::abs((b - a).normalized().x()) < std::cos(cfg.parallel_tolerance)) continue;
    if (std::abs(0.5 * (a.y() + b.y())) > 0.5 * o.clear_width - 0.25) continue;
    const double front = -0.5 * o.length - 0.5 * cfg.template_thickness;
    if (std::max(a.x(), b.x()) < back - cfg.back_gap && std::min(a.x(), b.x()) > front + 0.3) continue;
    if (!boatSide(D, faces, Vec2(std::cos(o.pose.psi), std::sin(o.pose.psi)), cfg)) return true;
  }
  return false;
}

/// Returns inside the slip or in its way in (entrance_length in front of its open face), occupied_margin clear of its walls and open face.
int insidePoints(const SlipObservation& o, const ScanPoints& points, const SurveyConfig& cfg) {
  const Pose2& p = o.pose;
  const double t = cfg.template_thickness, m = cfg.occupied_margin;
  const double x0 = -0.5 * o.length - 0.5 * t - cfg.entrance_length, x1 = 0.5 * o.length - 0.5 * t - m, y = 0.5 * o.clear_width - m;
  int n = 0;
  for (const Vec2& q : points.xy) {
    const Vec2 l = p.toLocal(q);
    if (l.x() > x0 && l.x() < x1 && std::abs(l.y()) < y) ++n;
  }
  return n;
}

}  // namespace

std::vector<SlipObservation> findSlips(const std::vector<Face>& faces, const ScanPoints& points, const ScanView& scan,
                                       const Pose2& mount, const SurveyConfig& cfg) {
  const Sight sight{scan, mount, points};
  std::vector<SlipObservation> found;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (std::size_t j = i + 1; j < faces.size(); ++j) {
      const auto pair = sidePair(faces[i], faces[j], sight, cfg);
      if (!pair || splitByAnother(*pair, faces, cfg)) continue;
      // A slip's side walls are piers or a quay; a moored boat's side is not one (two boats'
      // sides across a pier seen end-on looked like a slip).
      if (boatSide(faces[i], faces, pair->u, cfg) || boatSide(faces[j], faces, pair->u, cfg)) continue;
      std::optional<SlipObservation> best;
      for (const Face& C : faces) {
        auto o = closeSlip(*pair, C, sight, cfg);
        if (o && (!best || o->wall_points > best->wall_points) && !pierInside(*o, faces, cfg)) best = o;
      }
      for (const double sh : {1.0, -1.0}) {
        if (best) break;
        const auto C = backFromReturns(*pair, sh, sight, cfg);
        if (!C) continue;
        auto o = closeSlip(*pair, *C, sight, cfg);
        if (o && !pierInside(*o, faces, cfg)) best = o;
      }
      if (best) found.push_back(*best);
    }
  }
  for (const Face& A : faces) {  // slips with one side wall seen end-on
    if (boatSide(A, faces, A.line.direction(), cfg)) continue;
    for (const Face& C : faces) {
      for (const double side : {1.0, -1.0}) {
        const auto B = pierSeenEndOn(A, C, side, sight, cfg);
        if (!B) continue;
        const auto pair = sidePair(A, *B, sight, cfg);
        if (!pair || splitByAnother(*pair, faces, cfg)) continue;
        auto o = closeSlip(*pair, C, sight, cfg);
        if (!o || pierInside(*o, faces, cfg)) continue;
        o->inner_faces = false;
        found.push_back(*o);
      }
    }
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const SlipObservation& a, const SlipObservation& b) { return a.wall_points > b.wall_points; });
  std::vector<SlipObservation> out;
  for (SlipObservation& o : found) {
    bool dup = false;
    for (const SlipObservation& u : out) dup = dup || samePose(o.pose, u.pose);
    if (dup) continue;
    o.inside_points = insidePoints(o, points, cfg);
    o.occupied = o.inside_points >= cfg.occupied_min_points;
    out.push_back(o);
  }
  return out;
}

}  // namespace berth::perception
