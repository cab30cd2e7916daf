// The slip finder's searches beyond two side faces and a back face (slip_parts.hpp): a back too
// short for a face, a side pier seen end-on.
#include "ray_spacing.hpp"
#include "slip_parts.hpp"

namespace berth::perception::slip {

/// The back wall of a side pair that no face of its own closes: the returns across the pair's far
/// ends (at +u for sh = 1), fitted as one face. The piece of the back that shows between the
/// walls may be too short for a face, or its returns may have run into a side wall's.
std::optional<Face> backFromReturns(const SidePair& s, double sh, const Sight& sight, const SurveyConfig& cfg) {
  const double far = sh > 0 ? std::max(s.ia.hi, s.ib.hi) : std::min(s.ia.lo, s.ib.lo);
  const double clear_of = 0.5 * cfg.inlier_threshold;  // the side walls' own returns
  std::vector<Vec2> near_back;
  for (const Vec2& q : sight.points.xy) {
    const Vec2 d = q - s.origin;
    const double x = s.u.dot(d), y = s.n.dot(d);
    if (std::abs(x - far) < cfg.back_search && y > clear_of && y < s.offset - clear_of) near_back.push_back(q);
  }
  // Across the walls: a piece this short, seen at a slant, would take its direction from the range
  // noise along the rays (a 0.4 m piece fitted 30 degrees off).
  auto back = fitFace(near_back, sight.mount.position(), cfg, cfg.min_back_points, cfg.min_short_back_cover, s.u);
  // Seen from inside the slip, through its open end: returns across an open end seen from outside
  // (a moored boat's stern, a pier's tip) are no back.
  if (back && back->toward_sensor.dot(sh * s.u) >= 0.0) return std::nullopt;
  return back;
}

namespace {

/// The returns along the line through `on` (direction u, within tol of it) reach from `from` to
/// `to`: one lies at `to` or past it (the back's own, where the line meets it), or the last one is
/// within what the rays' spacing allows of it (returnGap, tol taken for one sigma of the range
/// noise: seen at a grazing angle, a wall's returns lie a metre apart and more at 13 m). The holes
/// between are not checked, whatever this said before the sixteenth session: checking them against
/// returnGap lost 21 of 6169 slips in the random views (BerthSurvey.MarinaViewsFromRandomPlaces*).
bool raysCover(const Sight& sight, const Vec2& on, const Vec2& u, double from, double to, double tol, double hole) {
  if (to < from) std::swap(from, to);
  const std::vector<double> at = sight.alongLine(on, u, tol);
  const Vec2 sensor = sight.mount.position();
  const double slant = std::abs(Vec2(-u.y(), u.x()).dot(sensor - on));
  const auto allowed = [&](double x) {
    return returnGap(sensor, on + x * u, u, slant, sight.scan.angle_increment, tol, hole, 1e9);
  };
  double reached = from;
  for (auto it = std::lower_bound(at.begin(), at.end(), from - hole); it != at.end(); ++it) {
    reached = std::max(reached, *it);
    if (reached >= to) return true;
  }
  return reached + allowed(reached) >= to;
}

}  // namespace

namespace {

/// The shadow a pier's tip casts on the back C (from A's line, across it along n).
struct TipShadow {
  double start = 0.0, end = 0.0;  ///< along C from A's line (m)
  double tip_range = 0.0;         ///< from the sensor to the shadow's first return (m)
  std::vector<double> x, y;       ///< its returns, along A and across it from A's mid (m)
};

/// The first shadow on C (the line o + xc u + t dc, met at y across A along n) that starts a slip's
/// width or more from A and is cast by 3 returns or more. A shadow that starts nearer A is not the
/// other pier's (a moored boat's in the slip): past it, C shows again before the tip's shadow. One
/// or two rays hidden are a noisy return, not a tip.
std::optional<TipShadow> tipShadow(const Sight& sight, const Vec2& o, const Vec2& u, const Vec2& n, double xc,
                                   const Vec2& dc, const Interval& ic, const SurveyConfig& cfg) {
  const auto onC = [&](double y) -> Vec2 { return o + xc * u + (y / dc.dot(n)) * dc; };
  const double step = 0.04, y_max = clearMax(cfg) + 2.0 * cfg.wall_thickness, y_past = 3.0;
  double y = 0.3;
  for (;;) {
    while (y < y_max && !sight.hidden(onC(y))) y += step;
    if (y < clearMin(cfg) && y < y_max) {
      while (y < y_max && sight.hidden(onC(y))) y += step;
      continue;
    }
    if (y > ic.hi + 0.3 || y >= y_max) return std::nullopt;  // no shadow cast on C, or nothing across it
    TipShadow t;
    t.start = y;
    // Followed past y_max to its end: cut there, a boat's or a quay's shadow would pass for a tip's.
    for (; y < y_max + y_past && sight.hidden(onC(y)); y += step) {
      if (const Vec2* q = sight.returnOf(sight.rayToward(onC(y)))) {
        t.x.push_back(u.dot(*q - o));
        t.y.push_back(n.dot(*q - o));
        if (t.tip_range == 0.0) t.tip_range = (*q - sight.mount.position()).norm();
      }
    }
    t.end = y;
    if (t.y.size() >= 3) {
      // A pier's end, 2 wall_thickness + 0.4 m across at most, casts a shadow as much wider on C as
      // C is farther from the sensor than the tip (a tip 1.5 m off, the quay 7 m: 4.7 times).
      const double widen = std::max(1.0, (onC(t.start) - sight.mount.position()).norm() / t.tip_range);
      if (t.end - t.start > (2.0 * cfg.wall_thickness + 0.4) * widen) return std::nullopt;  // a boat, a quay
      return t;
    }
  }
}

}  // namespace

std::optional<Face> pierSeenEndOn(const Face& A, const Face& C, double side, const Sight& sight, const SurveyConfig& cfg) {
  const Vec2 u = A.line.direction(), n = side * A.line.normal(), o = A.mid();
  const Vec2 dc = C.line.direction();
  if (&A == &C || std::abs(dc.dot(n)) < std::cos(cfg.parallel_tolerance)) return std::nullopt;
  const double xc = (C.line.d - C.line.normal().dot(o)) / C.line.normal().dot(u);  // C meets A's line at o + xc u
  const Interval ia = along(A, u, o);
  const double sh = xc > 0.0 ? 1.0 : -1.0;
  // A reaches C, or the rays towards the rest of its line, short of C, return from something nearer
  // (a moored boat in the slip).
  const double a_far = sh > 0.0 ? ia.hi : ia.lo, gap = sh * (xc - a_far);
  if (std::abs(gap) > cfg.back_search &&
      (gap < 0.0 || gap > cfg.max_bridge || !sight.hidden(o + (a_far + sh * std::min(0.4, gap - 0.1)) * u)))
    return std::nullopt;
  const auto shadow = tipShadow(sight, o, u, n, xc, dc, along(C, n, o), cfg);
  if (!shadow) return std::nullopt;
  const auto [y_lo, y_hi] = std::minmax_element(shadow->y.begin(), shadow->y.end());
  if (*y_hi - *y_lo > 2.0 * cfg.wall_thickness + 0.2) return std::nullopt;
  // The tip's returns on A's side of the pier: together along it (the range noise apart), or
  // spread along it, its face towards A seen at a grazing angle. That face is taken only where it
  // runs on to C, as a pier does (a moored boat's side stops short of the quay). The pier's far
  // face, seen past the tip, may show in the same shadow.
  std::vector<double> near_x, near_y;
  for (std::size_t i = 0; i < shadow->y.size(); ++i) {
    if (shadow->y[i] <= *y_lo + 0.5 * cfg.wall_thickness + 0.05) near_x.push_back(shadow->x[i]), near_y.push_back(shadow->y[i]);
  }
  if (near_x.size() < 3) return std::nullopt;
  std::sort(near_x.begin(), near_x.end());
  const std::size_t k = near_x.size() / 10;
  const double x_lo = near_x[k], x_hi = near_x[near_x.size() - 1 - k];
  double x_tip = near_x[near_x.size() / 2], y_in = 0.5 * (*y_lo + *y_hi) - 0.5 * cfg.wall_thickness;
  if (x_hi - x_lo > 2.0 * cfg.wall_thickness + 0.2) {
    x_tip = sh > 0 ? x_lo : x_hi;
    std::nth_element(near_y.begin(), near_y.begin() + static_cast<long>(near_y.size() / 2), near_y.end());
    const double y_face = near_y[near_y.size() / 2];
    if (!raysCover(sight, o + y_face * n, u, x_tip, xc - sh * cfg.back_gap, 0.5 * cfg.wall_thickness, cfg.bridge_hole))
      return std::nullopt;
    // The sensor beyond that face, as seen from A: it is the pier's far face, past a tip whose
    // returns did not show its near corner.
    y_in = n.dot(sight.mount.position() - o) > y_face ? y_face - cfg.wall_thickness : y_face;
  }
  const double len = sh * (xc - x_tip);
  if (len < cfg.size.min_side_length || len > cfg.size.max_side_length) return std::nullopt;
  Face B;
  B.line = Line2::throughPoint(o + y_in * n, u);
  const Vec2 d = B.line.direction(), p0 = o + y_in * n + x_tip * u, p1 = o + y_in * n + xc * u;
  const bool tip_first = d.dot(p0) < d.dot(p1);
  B.a = tip_first ? p0 : p1;
  B.b = tip_first ? p1 : p0;
  B.end_lo = d.dot(B.a);
  B.end_hi = d.dot(B.b);
  B.count = static_cast<int>(shadow->y.size());
  B.toward_sensor = -n;  // its inner face, towards A
  B.rms = cfg.inlier_threshold;
  return B;
}

bool tipBetween(const SidePair& s, const Face& C, const Sight& sight, const SurveyConfig& cfg) {
  // From either wall: the tip lies a slip's width or more from it (pierSeenEndOn) and short of the
  // other wall.
  for (const auto& [from, to] : {std::pair{s.A, s.B}, std::pair{s.B, s.A}}) {
    const Vec2 toward = from == s.A ? s.n : Vec2(-s.n);
    const double side = toward.dot(from->line.normal()) > 0.0 ? 1.0 : -1.0;
    const auto pier = pierSeenEndOn(*from, C, side, sight, cfg);
    if (pier && toward.dot(to->mid() - pier->mid()) > 0.3) return true;
  }
  return false;
}

}  // namespace berth::perception::slip
