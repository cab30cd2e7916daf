// findAlongside: gaps between moored boats along a quay face (berth_survey.hpp).
#include "berth/perception/berth_survey.hpp"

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
  return out;
}

}  // namespace berth::perception
