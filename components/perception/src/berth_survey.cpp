// The berth survey: wall faces of a whole scan, and the slips they make (berth_survey.hpp).
#include "berth/perception/berth_survey.hpp"

#include "berth/perception/detector_stages.hpp"
#include "ray_spacing.hpp"
#include "tls_line.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace berth::perception {
namespace {

/// A face while it is built: the indices of its returns.
struct FaceBuild {
  Face face;
  std::vector<int> idx;
};

/// Total least squares line of P[idx]; false for fewer than 2 points. With `normal`, the line
/// through their mean along it (least squares with the direction given).
bool fitLine(const std::vector<Vec2>& P, const std::vector<int>& idx, Line2& out, const std::optional<Vec2>& normal = {}) {
  if (idx.size() < 2) return false;
  Vec2 c = Vec2::Zero();
  for (int i : idx) c += P[static_cast<std::size_t>(i)];
  c /= static_cast<double>(idx.size());
  if (normal) {
    out = Line2::normalised(std::atan2(normal->y(), normal->x()), normal->dot(c));
    return true;
  }
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (int i : idx) {
    const Vec2 d = P[static_cast<std::size_t>(i)] - c;
    sxx += d.x() * d.x(), sxy += d.x() * d.y(), syy += d.y() * d.y();
  }
  const Vec2 n = tls::fromScatter(sxx, sxy, syy).normal;
  out = Line2::normalised(std::atan2(n.y(), n.x()), n.dot(c));
  return true;
}

/// Fits `fb` to its returns, twice keeping only the inliers; measures extent, rms, sensor side.
bool finishFace(const std::vector<Vec2>& P, const Vec2& sensor, const SurveyConfig& cfg, FaceBuild& fb,
                const std::optional<Vec2>& normal = {}) {
  Line2 line;
  for (int pass = 0; pass < 3; ++pass) {
    if (!fitLine(P, fb.idx, line, normal)) return false;
    if (pass == 2) break;
    std::vector<int> kept;
    const auto dist = line.distance();
    for (int i : fb.idx) {
      if (std::abs(dist(P[static_cast<std::size_t>(i)])) < cfg.inlier_threshold) kept.push_back(i);
    }
    fb.idx.swap(kept);
  }
  if (static_cast<int>(fb.idx.size()) < cfg.min_face_points) return false;
  const Vec2 u = line.direction();
  double lo = 1e300, hi = -1e300, ss = 0.0;
  const auto dist = line.distance();
  for (int i : fb.idx) {
    const Vec2& p = P[static_cast<std::size_t>(i)];
    lo = std::min(lo, u.dot(p));
    hi = std::max(hi, u.dot(p));
    ss += dist(p) * dist(p);
  }
  Face& f = fb.face;
  f.line = line;
  const Vec2 foot = line.d * line.normal();
  f.a = foot + lo * u;
  f.b = foot + hi * u;
  f.count = static_cast<int>(fb.idx.size());
  f.rms = std::sqrt(ss / static_cast<double>(fb.idx.size()));
  f.toward_sensor = line.signedDistance(sensor) >= 0.0 ? line.normal() : Vec2(-line.normal());
  return f.length() >= cfg.min_face_length;
}

/// Neighbouring returns farther apart than this at p start a new run.
double breakGap(const Vec2& p, const Vec2& sensor, double inc, const SurveyConfig& cfg) {
  return std::max(cfg.break_gap, 5.0 * (p - sensor).norm() * std::abs(inc));
}

/// Runs of neighbouring returns (index ranges into P, in ray order), the last joined to the first
/// when the scan closes on itself.
std::vector<std::vector<int>> runs(const std::vector<Vec2>& P, const Vec2& sensor, double inc, const SurveyConfig& cfg) {
  std::vector<std::vector<int>> out;
  const auto gap = [&](std::size_t i) { return breakGap(P[i], sensor, inc, cfg); };
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (out.empty() || (P[i] - P[i - 1]).norm() > gap(i)) out.emplace_back();
    out.back().push_back(static_cast<int>(i));
  }
  if (out.size() > 1 && (P.back() - P.front()).norm() <= gap(0)) {
    out.back().insert(out.back().end(), out.front().begin(), out.front().end());
    out.erase(out.begin());
  }
  return out;
}

/// Splits one run where it bends more than split_threshold off the chord of its piece (chord
/// ends: means of the first and last three returns), into `pieces`.
void splitRun(const std::vector<Vec2>& P, const std::vector<int>& run, const SurveyConfig& cfg,
              std::vector<std::vector<int>>& pieces) {
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, run.size()}};
  while (!stack.empty()) {
    const auto [lo, hi] = stack.back();
    stack.pop_back();
    if (hi - lo < static_cast<std::size_t>(cfg.min_face_points)) continue;
    const auto at = [&](std::size_t k) { return P[static_cast<std::size_t>(run[k])]; };
    const Vec2 p0 = (at(lo) + at(lo + 1) + at(lo + 2)) / 3.0;
    const Vec2 p1 = (at(hi - 1) + at(hi - 2) + at(hi - 3)) / 3.0;
    const Vec2 u = (p1 - p0).norm() > 1e-9 ? Vec2((p1 - p0).normalized()) : Vec2(1.0, 0.0);
    // A return's offset is the middle one of its own and its two neighbours': a corner moves all
    // three off the chord, one return thrown off by the range noise (3 sigma is 0.3 m) does not.
    const auto offset = [&](std::size_t k) {
      const Vec2 d = at(k) - p0;
      return std::abs(d.x() * u.y() - d.y() * u.x());
    };
    std::size_t worst = lo;
    double dmax = 0.0;
    for (std::size_t k = lo + 1; k + 1 < hi; ++k) {
      const double a = offset(k - 1), b = offset(k), c = offset(k + 1);
      const double off = std::max(std::min(a, b), std::min(std::max(a, b), c));
      if (off > dmax) dmax = off, worst = k;
    }
    if (dmax > cfg.split_threshold && worst > lo + 2 && worst + 3 < hi) {
      stack.push_back({worst, hi});
      stack.push_back({lo, worst});
      continue;
    }
    pieces.emplace_back(run.begin() + static_cast<long>(lo), run.begin() + static_cast<long>(hi));
  }
}

/// Two faces on one line (within 3° and 0.1 m) whose extents are at most 2 m apart.
bool collinear(const Face& f, const Face& g) {
  if (std::abs(f.line.direction().dot(g.line.direction())) < std::cos(0.05)) return false;
  if (std::abs(f.line.signedDistance(g.mid())) > 0.1 || std::abs(g.line.signedDistance(f.mid())) > 0.1) return false;
  const Vec2 u = f.line.direction();
  const double f0 = std::min(u.dot(f.a), u.dot(f.b)), f1 = std::max(u.dot(f.a), u.dot(f.b));
  const double g0 = std::min(u.dot(g.a), u.dot(g.b)), g1 = std::max(u.dot(g.a), u.dot(g.b));
  return std::max(f0, g0) - std::min(f1, g1) < 2.0;
}

/// Most (70 %) of `piece`'s returns lie on `f`'s line (within tol), at most 2 m beyond its ends (as
/// collinear): a piece of f's wall that the split put in a run of its own, fitted at a slant (4
/// degrees off a pier's face, 2.5 off the quay) with its few returns' range noise.
bool pieceOf(const std::vector<Vec2>& P, const Face& f, const FaceBuild& piece, double tol) {
  if (piece.face.length() > f.length()) return false;
  const Vec2 u = f.line.direction();
  const double f0 = std::min(u.dot(f.a), u.dot(f.b)) - 2.0, f1 = std::max(u.dot(f.a), u.dot(f.b)) + 2.0;
  const auto dist = f.line.distance();
  std::size_t on = 0;
  for (int i : piece.idx) {
    const Vec2& p = P[static_cast<std::size_t>(i)];
    on += std::abs(dist(p)) < tol && u.dot(p) > f0 && u.dot(p) < f1;
  }
  return static_cast<double>(on) >= 0.7 * static_cast<double>(piece.idx.size());
}

/// A face's extent grown along its line over every return of the scan within `band` of it, as
/// long as they follow one another without a gap over 0.2 m, or over what the rays' spacing there
/// allows (returnGap, 1.5 m at most; with angle_increment > 0): the split at a corner cuts a wall's returns short
/// of it, a grazing wall's sparse returns fall out of its runs, and the length of a slip is
/// measured at its walls' ends.
void growExtent(const std::vector<Vec2>& P, Face& f, double band, int trim, const Vec2& sensor, double angle_increment,
                std::vector<double>& along) {
  const Vec2 u = f.line.direction();
  along.clear();
  const auto dist = f.line.distance();
  for (const Vec2& p : P) {
    if (std::abs(dist(p)) < band) along.push_back(u.dot(p));
  }
  std::sort(along.begin(), along.end());
  const Vec2 foot = f.line.d * f.line.normal();
  const double slant = std::abs(dist(sensor));
  const auto gap = [&](double s) {
    return returnGap(sensor, foot + s * u, u, slant, angle_increment, band, 0.2, 1.5);  // band: one sigma
  };
  double lo = u.dot(f.a), hi = u.dot(f.b);
  const auto start = std::lower_bound(along.begin(), along.end(), hi);
  for (auto it = start; it != along.end() && *it - hi < gap(hi); ++it) hi = std::max(hi, *it);
  for (auto it = std::make_reverse_iterator(std::lower_bound(along.begin(), along.end(), lo));
       it != along.rend() && lo - *it < gap(lo); ++it)
    lo = std::min(lo, *it);
  f.a = foot + lo * u;
  f.b = foot + hi * u;
  const auto first = std::lower_bound(along.begin(), along.end(), lo);
  const auto last = std::upper_bound(along.begin(), along.end(), hi);
  const long n = last - first, k = std::min<long>(trim, n / 10);
  f.end_lo = n > 0 ? *(first + k) : lo;
  f.end_hi = n > 0 ? *(last - 1 - k) : hi;
}

}  // namespace

std::vector<Face> extractFaces(const ScanPoints& points, const Vec2& sensor, double angle_increment,
                               const SurveyConfig& cfg) {
  const std::vector<Vec2>& P = points.xy;
  std::vector<std::vector<int>> pieces;
  for (const auto& run : runs(P, sensor, angle_increment, cfg)) splitRun(P, run, cfg, pieces);
  std::vector<FaceBuild> faces;
  // Two neighbouring pieces of one run, each too short for a face, that make one together: a wall
  // seen head-on through range noise as large as the split threshold (3 sigma across it) was split
  // in two (the 1.2 m end of a moored boat, in halves of 0.54 and 0.66 m). Pieces of two runs are
  // not neighbours: a piece of the quay and a pier's tip 5 m before it made a face along the rays.
  std::vector<int> held;  // the last piece that made no face, while the next may continue it
  for (auto& piece : pieces) {
    FaceBuild fb{{}, piece};
    if (finishFace(P, sensor, cfg, fb)) {
      faces.push_back(std::move(fb));
      held.clear();
      continue;
    }
    const auto at = [&](int i) -> const Vec2& { return P[static_cast<std::size_t>(i)]; };
    if (!held.empty() && held.back() + 1 == piece.front() &&
        (at(piece.front()) - at(held.back())).norm() <= breakGap(at(piece.front()), sensor, angle_increment, cfg)) {
      FaceBuild both{{}, held};
      both.idx.insert(both.idx.end(), piece.begin(), piece.end());
      if (finishFace(P, sensor, cfg, both) && both.face.rms < 0.5 * cfg.inlier_threshold) {
        faces.push_back(std::move(both));
        held.clear();
        continue;
      }
    }
    held = std::move(piece);
  }
  // A wall seen in pieces (occluded in between, or split over one stretch) is one face.
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t i = 0; i < faces.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < faces.size() && !merged; ++j) {
        if (!collinear(faces[i].face, faces[j].face) && !pieceOf(P, faces[i].face, faces[j], cfg.inlier_threshold) &&
            !pieceOf(P, faces[j].face, faces[i], cfg.inlier_threshold))
          continue;
        FaceBuild both{{}, faces[i].idx};
        both.idx.insert(both.idx.end(), faces[j].idx.begin(), faces[j].idx.end());
        if (!finishFace(P, sensor, cfg, both)) continue;
        faces[i] = std::move(both);
        faces.erase(faces.begin() + static_cast<long>(j));
        merged = true;
      }
    }
  }
  std::vector<Face> out;
  std::vector<double> along;
  for (const FaceBuild& fb : faces) {
    out.push_back(fb.face);
    growExtent(P, out.back(), 0.5 * cfg.inlier_threshold, cfg.end_trim, sensor, angle_increment, along);
  }
  return out;
}

std::optional<Face> fitFace(const std::vector<Vec2>& P, const Vec2& sensor, const SurveyConfig& cfg, int min_points,
                            double min_length, const std::optional<Vec2>& normal) {
  SurveyConfig c = cfg;
  c.min_face_points = min_points;
  c.min_face_length = min_length;
  FaceBuild fb;
  fb.idx.resize(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) fb.idx[i] = static_cast<int>(i);
  if (!finishFace(P, sensor, c, fb, normal)) return std::nullopt;
  std::vector<double> along;
  growExtent(P, fb.face, 0.5 * cfg.inlier_threshold, cfg.end_trim, sensor, 0.0, along);  // gaps to 0.2 m + the noise along
  return fb.face;
}

DockTemplate SlipObservation::tpl(double thickness, double approach) const {
  DockTemplate t;
  if (alongside) {
    t.side_length = 2.0 * standoff;
    t.half_width = 0.5 * (length + thickness);
    t.back_offset = standoff + 0.5 * thickness;
    t.wall_thickness = thickness;
    t.entry_distance = standoff + approach;
    return t;
  }
  t.side_length = length;
  t.half_width = 0.5 * (clear_width + thickness);
  t.back_offset = 0.5 * length;
  t.wall_thickness = thickness;
  t.entry_distance = 0.5 * length + approach;
  return t;
}

Pose2 SlipObservation::dockPose() const {
  return alongside ? Pose2{pose.x, pose.y, wrapAngle(pose.psi - 0.5 * 3.14159265358979323846)} : pose;
}

Vec2 SlipObservation::entry(double approach) const {
  const Vec2 h(std::cos(pose.psi), std::sin(pose.psi));
  // Alongside: out from the quay (the vessel's port side, with the quay to starboard).
  if (alongside) return pose.position() + (standoff + approach) * Vec2(-h.y(), h.x());
  return pose.position() - (0.5 * length + approach) * h;
}

SlipObservation SlipObservation::transformed(const Pose2& frame) const {
  SlipObservation o = *this;
  o.pose = frame.compose(pose);
  for (Segment& s : o.faces) s = {frame.toParent(s.a), frame.toParent(s.b)};
  return o;
}

}  // namespace berth::perception
