// The slip finder's searches beyond two side faces and a back face (slip_parts.hpp): a back too
// short for a face, a side pier seen end-on.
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
  auto back = fitFace(near_back, sight.mount.position(), cfg, cfg.min_back_points, cfg.min_back_cover, s.u);
  // Seen from inside the slip, through its open end: returns across an open end seen from outside
  // (a moored boat's stern, a pier's tip) are no back.
  if (back && back->toward_sensor.dot(sh * s.u) >= 0.0) return std::nullopt;
  return back;
}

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
  const auto onC = [&](double y) -> Vec2 { return o + xc * u + (y / dc.dot(n)) * dc; };
  const Interval ic = along(C, n, o);
  const double step = 0.04, y_max = clearMax(cfg) + 2.0 * cfg.wall_thickness;
  double y = 0.3;
  // A shadow on C that starts nearer A than a slip's width is not the other pier's (a moored boat's
  // in the slip): past it, C shows again before the tip's shadow.
  for (;;) {
    while (y < y_max && !sight.hidden(onC(y))) y += step;
    if (y >= clearMin(cfg) || y >= y_max) break;
    while (y < y_max && sight.hidden(onC(y))) y += step;
  }
  if (y > ic.hi + 0.3) return std::nullopt;  // C's returns stop short of it: no shadow cast on C
  if (y >= y_max) return std::nullopt;       // nothing across the back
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
  // The tip's returns on A's side of the pier lie together along it too (the range noise apart);
  // spread along it, they are the pier's face towards A seen at a grazing angle (a face of its own,
  // or no slip). Its far face, seen past the tip, may show in the same shadow.
  std::vector<double> near_x;
  for (std::size_t i = 0; i < tip_y.size(); ++i) {
    if (tip_y[i] <= *y_lo + 0.5 * cfg.wall_thickness + 0.05) near_x.push_back(tip_x[i]);
  }
  if (near_x.size() < 3) return std::nullopt;
  std::sort(near_x.begin(), near_x.end());
  const std::size_t k = near_x.size() / 10;
  if (near_x[near_x.size() - 1 - k] - near_x[k] > 2.0 * cfg.wall_thickness + 0.2) return std::nullopt;
  const double x_tip = near_x[near_x.size() / 2], len = sh * (xc - x_tip);
  if (len < cfg.size.min_side_length || len > cfg.size.max_side_length) return std::nullopt;
  const double y_in = 0.5 * (*y_lo + *y_hi) - 0.5 * cfg.wall_thickness;
  Face B;
  B.line = Line2::throughPoint(o + y_in * n, u);
  const Vec2 d = B.line.direction(), p0 = o + y_in * n + x_tip * u, p1 = o + y_in * n + xc * u;
  const bool tip_first = d.dot(p0) < d.dot(p1);
  B.a = tip_first ? p0 : p1;
  B.b = tip_first ? p1 : p0;
  B.end_lo = d.dot(B.a);
  B.end_hi = d.dot(B.b);
  B.count = static_cast<int>(tip_y.size());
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
