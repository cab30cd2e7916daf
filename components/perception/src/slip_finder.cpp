// findSlips: the slips a scan's wall faces make (berth_survey.hpp).
#include "berth/perception/berth_survey.hpp"

#include "berth/perception/detector_stages.hpp"
#include "slip_parts.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace berth::perception {
namespace {

using namespace slip;

/// The pair in the frame of its longer face, whose direction is the better measured (a short
/// face seen at a grazing angle tilts with its few returns).
std::optional<SidePair> sidePair(const Face& A, const Face& B, const Sight& sight, const SurveyConfig& cfg) {
  if (B.length() > A.length()) return sidePair(B, A, sight, cfg);
  if (!parallel(A, B, cfg.parallel_tolerance)) return std::nullopt;
  SidePair s{&A, &B, A.line.direction(), A.line.normal(), A.mid(), A.line.signedDistance(B.mid()), 0, 0, {false, false}, {}, {}, {}, {}};
  if (s.offset < 0.0) s.n = -s.n, s.offset = -s.offset;
  const double t = cfg.wall_thickness;
  s.inner[0] = A.toward_sensor.dot(s.n) > 0.0;
  s.inner[1] = B.toward_sensor.dot(s.n) < 0.0;
  s.clear = s.offset - (s.inner[0] ? 0.0 : t) - (s.inner[1] ? 0.0 : t);
  if (s.clear < clearMin(cfg) || s.clear > clearMax(cfg)) return std::nullopt;
  s.axis = (s.inner[0] ? 0.0 : t) + 0.5 * s.clear;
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
/// slip it looks into. The end is across within twice parallel_tolerance: seen head-on, its 1.2 m
/// take their direction from the range noise along the rays (7.4 degrees off, in S4).
bool boatSide(const Face& D, const std::vector<Face>& faces, const Vec2& u, const SurveyConfig& cfg) {
  const double min_end = std::max(0.6, 3.0 * cfg.wall_thickness);
  for (const Face& E : faces) {
    if (&E == &D || E.length() < min_end) continue;
    if (std::abs(E.line.direction().dot(u)) > std::sin(2.0 * cfg.parallel_tolerance)) continue;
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

/// The back of a side pair (its line across the mid-line at p0 + tau u) out of view behind a moored
/// boat that fills the slip: 90 % of the rays towards it between the walls return from something
/// nearer, and 50 % from something in the slip, 0.3 m or more clear of both walls, within a
/// slip's length of the back (the rest, near the walls, behind a pier's tip or the walls).
bool backBehindABoat(const SidePair& s, const Vec2& p0, double tau, const Sight& sight, const SurveyConfig& cfg) {
  int hidden = 0, behind = 0, n = 0;
  for (double y = -0.5 * s.clear + 0.1; y <= 0.5 * s.clear - 0.1; y += 0.1, ++n) {
    const Vec2 q = p0 + tau * s.u + y * s.n;
    if (!sight.hidden(q)) continue;
    ++hidden;
    const Vec2* r = sight.returnOf(sight.rayToward(q));
    behind += r && std::abs(s.n.dot(*r - p0)) < 0.5 * s.clear - 0.3 &&
              std::abs(s.u.dot(*r - p0) - tau) < cfg.size.max_side_length;
  }
  return n > 0 && hidden >= 0.9 * n && behind >= 0.5 * n;
}

/// The back wall of a side pair: a face across the mid-line at both walls' far ends, showing over
/// min_cover or more of the width, or its line there out of view behind a moored boat (the slip is
/// then occupied, its length measured to that line). Returns the slip without its occupancy.
std::optional<SlipObservation> closeSlip(const SidePair& s, const Face& C, const Sight& sight, const SurveyConfig& cfg,
                                         double min_cover) {
  // A short piece of the back (between a moored boat and a pier) has a noisy direction: up to
  // twice the tolerance, and then its place along the slip is its middle's, not where its line
  // meets the mid-line.
  const double tilt = std::abs(C.line.direction().dot(s.u));
  if (&C == s.A || &C == s.B || tilt > std::sin(2.0 * cfg.parallel_tolerance)) return std::nullopt;
  const Vec2 p0 = s.origin + s.axis * s.n;
  const Vec2 nc = C.line.normal();
  if (std::abs(nc.dot(s.u)) < 1e-6) return std::nullopt;
  double tau = tilt > std::sin(cfg.parallel_tolerance) ? s.u.dot(C.mid() - p0)
                                                             : (C.line.d - nc.dot(p0)) / nc.dot(s.u);  // C meets the mid-line at p0 + tau u
  const double la = s.n.dot(C.a - p0), lb = s.n.dot(C.b - p0);
  const double cover = std::min(std::max(la, lb), 0.5 * s.clear - 0.1) - std::max(std::min(la, lb), -0.5 * s.clear + 0.1);
  // Behind a boat: C's line there is that of its end nearer the slip, across the walls (a short
  // piece of the quay beside the slip, extrapolated along its own direction, would be off by its
  // tilt times the way).
  const bool behind_boat = cover < min_cover;
  if (behind_boat) {
    tau = s.u.dot((std::abs(la) < std::abs(lb) ? C.a : C.b) - p0);
    if (!backBehindABoat(s, p0, tau, sight, cfg)) return std::nullopt;
  }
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
    // Behind a boat: one side wall reaches the back's line in view; the other may end short of it,
    // hidden, only where its face towards the slip is in view.
    const auto direct = [&](int w) { return sh * (tau - f[w]) >= -0.4 && sh * (tau - f[w]) <= cfg.back_gap; };
    if (behind_boat && !(direct(0) && (direct(1) || s.inner[1])) && !(direct(1) && s.inner[0])) continue;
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
    o.inner_faces = s.inner[0] && s.inner[1] && back_inner && (seen[0] || seen[1]) && !behind_boat;
    const Vec2 c = p0 + tau_in * s.u - (0.5 * o.length - 0.5 * tc) * h;
    o.pose = {c.x(), c.y(), std::atan2(h.y(), h.x())};
    const Vec2 left(-h.y(), h.x());
    const double back = 0.5 * o.length - 0.5 * tc, front = -0.5 * o.length - 0.5 * tc, hw = 0.5 * s.clear;
    const auto at = [&](double x, double y) -> Vec2 { return c + x * h + y * left; };
    o.faces = {Segment{at(front, hw), at(back, hw)}, Segment{at(front, -hw), at(back, -hw)},
               Segment{at(back, -hw), at(back, hw)}};
    o.wall_points = s.A->count + s.B->count + C.count;
    o.rms = std::max({s.A->rms, s.B->rms, C.rms});
    if (behind_boat && insidePoints(o, sight.points, cfg) < cfg.occupied_min_points) continue;
    return o;
  }
  return std::nullopt;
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

/// A face of the scan along the guessed wall B (parallel, within a wall's thickness of its line,
/// overlapping it over min_overlap), or null: B's pier is in view along its face, not only at its
/// tip.
const Face* faceAlong(const Face& B, const std::vector<Face>& faces, const SurveyConfig& cfg) {
  const Vec2 u = B.line.direction();
  const Interval ib = along(B, u, B.a);
  for (const Face& D : faces) {
    if (!parallel(D, B, cfg.parallel_tolerance) || std::abs(B.line.signedDistance(D.mid())) > 1.5 * cfg.wall_thickness)
      continue;
    const Interval id = along(D, u, B.a);
    if (std::min(ib.hi, id.hi) - std::max(ib.lo, id.lo) >= cfg.min_overlap) return &D;
  }
  return nullptr;
}

/// Whether a guessed pier B's end a is its tip, the end away from the back C it runs to.
bool tipIsA(const Face& B, const Face& C) {
  return std::abs(C.line.signedDistance(B.a)) > std::abs(C.line.signedDistance(B.b));
}

/// B's tip moved out to where D, a face along it, ends: the pier's face runs to its tip. B's own
/// tip came from the shadow on the back C, which a face seen along its length casts from a point
/// along it, not from its end (a second S4, 2.7 m long, beside the 4 m one).
void reachTipOf(const Face& D, const Face& C, Face& B) {
  const Vec2 d = B.line.direction();
  const bool a_is_tip = tipIsA(B, C);
  const double s = d.dot(a_is_tip ? B.a : B.b);
  const double ends[2] = {d.dot(D.a), d.dot(D.b)};
  const double tip = a_is_tip ? std::min({s, ends[0], ends[1]}) : std::max({s, ends[0], ends[1]});
  const Vec2 foot = B.line.d * B.line.normal();
  (a_is_tip ? B.a : B.b) = foot + tip * d;
  (a_is_tip ? B.end_lo : B.end_hi) = tip;
}

/// B's tip on a face across B longer than a pier's end (2 wall_thickness + 0.4 m): the shadow was
/// a moored boat's, cast by its end seen head-on (S3's boat, 1.4 m across, made a slip 2.3 m wide
/// beside it).
bool tipOnAWallAcross(const Face& B, const Face& C, const std::vector<Face>& faces, const SurveyConfig& cfg) {
  const Vec2 tip = tipIsA(B, C) ? B.a : B.b;
  for (const Face& E : faces) {
    if (E.length() <= 2.0 * cfg.wall_thickness + 0.4 || !parallel(E, C, cfg.parallel_tolerance)) continue;
    if (Segment{E.a, E.b}.distanceTo(tip) < 0.5 * cfg.inlier_threshold + cfg.wall_thickness) return true;
  }
  return false;
}

/// Two observations of one slip: the same heading, their backs on one line (within a wall's
/// thickness) and their centres a half width apart or less across it. Their lengths may differ
/// (a side wall's face seen short of its tip, and the tip's shadow, gave 2.9 and 4.0 m for S1).
bool sameSlip(const SlipObservation& a, const SlipObservation& b, const SurveyConfig& cfg) {
  if (std::abs(wrapAngle(a.pose.psi - b.pose.psi)) > cfg.parallel_tolerance) return false;
  const Vec2 h(std::cos(a.pose.psi), std::sin(a.pose.psi));
  // (-> Vec2: an Eigen expression returned by auto would outlive the temporaries it refers to.)
  const auto back = [&](const SlipObservation& o) -> Vec2 {
    return o.pose.position() + (0.5 * o.length - 0.5 * cfg.template_thickness) * h;
  };
  const Vec2 d = back(b) - back(a);
  return std::abs(h.dot(d)) < cfg.wall_thickness &&
         std::abs(Vec2(-h.y(), h.x()).dot(d)) < 0.5 * std::min(a.clear_width, b.clear_width);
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
        auto o = closeSlip(*pair, C, sight, cfg, cfg.min_back_cover);
        if (o && (!best || o->wall_points > best->wall_points) && !pierInside(*o, faces, cfg) &&
            !tipBetween(*pair, C, sight, cfg))
          best = o;
      }
      for (const double sh : {1.0, -1.0}) {
        if (best) break;
        const auto C = backFromReturns(*pair, sh, sight, cfg);
        if (!C) continue;
        auto o = closeSlip(*pair, *C, sight, cfg, cfg.min_short_back_cover);
        if (o && !pierInside(*o, faces, cfg) && !tipBetween(*pair, *C, sight, cfg)) best = o;
      }
      if (best) found.push_back(*best);
    }
  }
  for (const Face& A : faces) {  // slips with one side wall seen end-on
    if (boatSide(A, faces, A.line.direction(), cfg)) continue;
    for (const Face& C : faces) {
      for (const double side : {1.0, -1.0}) {
        auto B = pierSeenEndOn(A, C, side, sight, cfg);
        if (!B) continue;
        if (const Face* D = faceAlong(*B, faces, cfg)) reachTipOf(*D, C, *B);
        if (tipOnAWallAcross(*B, C, faces, cfg)) continue;
        const auto pair = sidePair(A, *B, sight, cfg);
        if (!pair || splitByAnother(*pair, faces, cfg)) continue;
        // C may be a piece of the quay beside the slip (its own back hidden, or too short for a face).
        auto o = closeSlip(*pair, C, sight, cfg, cfg.min_back_cover);
        for (const double sh : {1.0, -1.0}) {
          if (o) break;
          if (const auto back = backFromReturns(*pair, sh, sight, cfg))
            o = closeSlip(*pair, *back, sight, cfg, cfg.min_short_back_cover);
        }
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
    for (const SlipObservation& u : out) dup = dup || samePose(o.pose, u.pose) || sameSlip(o, u, cfg);
    if (dup) continue;
    o.inside_points = insidePoints(o, points, cfg);
    o.occupied = o.inside_points >= cfg.occupied_min_points;
    out.push_back(o);
  }
  return out;
}

}  // namespace berth::perception
