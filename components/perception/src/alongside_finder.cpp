// findAlongside: gaps between moored boats along a quay face; findQuay: a tracked berth's quay
// face alone (berth_survey.hpp).
#include "berth/perception/berth_survey.hpp"

#include "berth/perception/detector_stages.hpp"
#include "tls_line.hpp"

#include <algorithm>
#include <cmath>

namespace berth::perception {
namespace {

/// A moored boat's outer side along the quay: its extent along the quay's direction and how far
/// off the quay face it lies.
struct BoatSide {
  double lo, hi, offset;
};

/// The boats along quay face Q (u along it, n from it to the water), sorted along u.
std::vector<BoatSide> boatsAlong(const Face& Q, const Vec2& u, const Vec2& n, const std::vector<Face>& faces,
                                 const SurveyConfig& cfg) {
  std::vector<BoatSide> boats;
  for (const Face& B : faces) {
    if (&B == &Q || std::abs(B.line.direction().dot(u)) < std::cos(cfg.parallel_tolerance)) continue;
    const double off = n.dot(B.mid() - Q.mid());
    if (off < cfg.boat_offset_min || off > cfg.boat_offset_max) continue;
    const double a = u.dot(B.a - Q.mid()), b = u.dot(B.b - Q.mid());
    boats.push_back({std::min(a, b), std::max(a, b), off});
  }
  std::sort(boats.begin(), boats.end(), [](const BoatSide& x, const BoatSide& y) { return x.lo < y.lo; });
  return boats;
}

}  // namespace

std::vector<SlipObservation> findAlongside(const std::vector<Face>& faces, const ScanPoints& points,
                                           const SurveyConfig& cfg) {
  std::vector<SlipObservation> out;
  for (const Face& Q : faces) {
    if (Q.length() < cfg.min_quay_length) continue;
    const Vec2 n = Q.toward_sensor, u = Q.line.direction();
    const double q0 = std::min(u.dot(Q.a - Q.mid()), u.dot(Q.b - Q.mid()));
    const double q1 = std::max(u.dot(Q.a - Q.mid()), u.dot(Q.b - Q.mid()));
    const std::vector<BoatSide> boats = boatsAlong(Q, u, n, faces, cfg);
    for (std::size_t i = 0; i + 1 < boats.size(); ++i) {
      const BoatSide& A = boats[i];
      const BoatSide& B = boats[i + 1];
      const double gap = B.lo - A.hi, mid = 0.5 * (A.hi + B.lo);
      if (gap < cfg.min_gap || mid - 0.5 < q0 || mid + 0.5 > q1) continue;  // the quay shows across it
      SlipObservation o;
      o.alongside = true;
      o.standoff = cfg.alongside_standoff;
      o.length = gap;
      o.clear_width = std::min(A.offset, B.offset);
      const Vec2 h(n.y(), -n.x());  // the quay to starboard
      const Vec2 c = Q.mid() + mid * u + cfg.alongside_standoff * n;
      o.pose = {c.x(), c.y(), std::atan2(h.y(), h.x())};
      const auto at = [&](double s, double off) -> Vec2 { return Q.mid() + s * u + off * n; };
      o.faces = {Segment{at(A.hi, 0.0), at(A.hi, A.offset)}, Segment{at(B.lo, 0.0), at(B.lo, B.offset)},
                 Segment{at(A.hi, 0.0), at(B.lo, 0.0)}};
      o.wall_points = Q.count;
      o.rms = Q.rms;
      o.inner_faces = true;
      for (const Vec2& p : points.xy) {
        const double s = u.dot(p - Q.mid()), off = n.dot(p - Q.mid());
        o.inside_points += s > A.hi + 0.3 && s < B.lo - 0.3 && off > 0.35 && off < o.clear_width;
      }
      o.occupied = o.inside_points >= cfg.occupied_min_points;
      out.push_back(o);
    }
  }
  // One gap seen along two faces (a piece of the quay split off its face, at a slant): the view
  // along more of the quay's returns is kept.
  std::stable_sort(out.begin(), out.end(),
                   [](const SlipObservation& a, const SlipObservation& b) { return a.wall_points > b.wall_points; });
  std::vector<SlipObservation> kept;
  for (const SlipObservation& o : out) {
    if (std::none_of(kept.begin(), kept.end(), [&](const SlipObservation& k) { return samePose(k.pose, o.pose); }))
      kept.push_back(o);
  }
  return kept;
}

double QuayView::sigmaOffset() const {
  return std::max(0.005, 2.0 * rms / std::sqrt(std::max(2.0, static_cast<double>(count))));
}

double QuayView::sigmaAngle() const {
  const double n = std::max(2.0, static_cast<double>(count));
  return std::max(0.002, 2.0 * rms * std::sqrt(12.0 / n) / std::max(0.5, spread));
}

namespace {

/// Total least squares line through the points of `pts` within `keep` of the line (c, normal),
/// or all of them with keep < 0. Returns the count used.
int fitLine(const std::vector<Vec2>& pts, double keep, Vec2& c, Vec2& normal, double& rms, double& spread) {
  Vec2 sum = Vec2::Zero();
  int n = 0;
  const Vec2 c0 = c, n0 = normal;
  const auto kept = [&](const Vec2& p) { return keep < 0.0 || std::abs(n0.dot(p - c0)) <= keep; };
  for (const Vec2& p : pts) {
    if (kept(p)) sum += p, ++n;
  }
  if (n < 2) return n;
  c = sum / n;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;  // the scatter matrix [[sxx, sxy], [sxy, syy]]
  for (const Vec2& p : pts) {
    if (!kept(p)) continue;
    const Vec2 d = p - c;
    sxx += d.x() * d.x(), sxy += d.x() * d.y(), syy += d.y() * d.y();
  }
  const tls::Axes axes = tls::fromScatter(sxx, sxy, syy);
  normal = axes.normal;
  rms = std::sqrt(axes.across / n);
  spread = std::sqrt(12.0 * axes.along / n);
  return n;
}

}  // namespace

std::optional<QuayView> findQuay(const ScanPoints& points, const Vec2& quay_point, const Vec2& axis,
                                 double half_length, const SurveyConfig& cfg) {
  const Vec2 along(-axis.y(), axis.x());
  const double reach = std::max(0.5, half_length - 0.75);
  std::vector<Vec2> band;
  for (const Vec2& p : points.xy) {
    const Vec2 d = p - quay_point;
    if (std::abs(axis.dot(d)) <= cfg.quay_gate_offset && std::abs(along.dot(d)) <= reach) band.push_back(p);
  }
  QuayView q;
  Vec2 normal = axis;
  if (fitLine(band, -1.0, q.centroid, normal, q.rms, q.spread) < 30) return std::nullopt;
  q.count = fitLine(band, std::max(0.1, 3.0 * q.rms), q.centroid, normal, q.rms, q.spread);
  if (q.count < 30 || q.spread < 1.5) return std::nullopt;
  if (normal.dot(axis) > 0.0) normal = -normal;
  if (-normal.dot(axis) < std::cos(cfg.quay_gate_angle)) return std::nullopt;
  q.toward_water = normal;
  return q;
}

std::optional<GapEnds> findGapEnds(const ScanPoints& points, const Vec2& quay_point, const Vec2& axis, double out_lo,
                                   double out_hi, double reach) {
  const Vec2 along(-axis.y(), axis.x());
  std::vector<double> ahead, behind;
  for (const Vec2& p : points.xy) {
    const Vec2 d = p - quay_point;
    const double out = -axis.dot(d), s = along.dot(d);
    if (out < out_lo || out > out_hi || std::abs(s) > reach) continue;
    (s > 0.0 ? ahead : behind).push_back(std::abs(s));
  }
  // The end: the median of the returns within 0.4 m of the fifth nearest (not the nearest, which
  // the range noise brings closer), and how well it is known.
  const auto end = [](std::vector<double>& v, double& sigma) -> std::optional<double> {
    if (v.size() < 10) return std::nullopt;
    std::sort(v.begin(), v.end());
    const auto last = std::upper_bound(v.begin(), v.end(), v[4] + 0.4);
    const auto n = last - v.begin();
    sigma = std::max(0.01, 2.0 * 0.1 / std::sqrt(static_cast<double>(n)));
    return v[static_cast<std::size_t>(n / 2)];
  };
  GapEnds g;
  const auto hi = end(ahead, g.sigma_hi), lo = end(behind, g.sigma_lo);
  if (!hi || !lo) return std::nullopt;
  g.hi = *hi, g.lo = -*lo;
  return g;
}

}  // namespace berth::perception
