// The size search (template.estimate_size; issue #14, berths of any size): the hypotheses of
// every size the walls show, ranked and refined per size, and the best one's size fitted.
#include "berth/perception/detector_stages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace berth::perception {
namespace {

bool sameSize(const DockTemplate& a, const DockTemplate& b) {
  return std::abs(a.half_width - b.half_width) < 0.02 && std::abs(a.side_length - b.side_length) < 0.02;
}

struct SizeGroup {
  DockTemplate tpl;
  std::vector<Pose2> poses;
};

std::vector<SizeGroup> groupBySize(const std::vector<SizedHypothesis>& hypotheses) {
  std::vector<SizeGroup> groups;
  for (const SizedHypothesis& h : hypotheses) {
    auto g = std::find_if(groups.begin(), groups.end(), [&](const SizeGroup& x) { return sameSize(x.tpl, h.tpl); });
    if (g == groups.end()) {
      groups.push_back({h.tpl, {}});
      g = groups.end() - 1;
    }
    g->poses.push_back(h.pose);
  }
  return groups;
}

struct Candidate {
  RefinedPose refined;
  std::size_t group = 0;
};

/// The outermost open-end mark (dock-frame x) on side wall k (0 left, 1 right), or +inf.
double openEndOn(const ScoringScan& s, const Pose2& pose, const DockTemplate& tpl, int k) {
  const Vec2 sensor = pose.toLocal(s.sensor);
  const double hw = k == 0 ? tpl.half_width : -tpl.half_width;
  // The near face (towards the sensor) and the far one: a ray that meets the wall at all (its
  // face, or its end) returns between the two lines. Seen from in front of the open face, the wall's
  // end face shows and the last ray that meets the wall grazes the far corner; from beside or
  // inside, the near one.
  const double toward = sensor.y() >= hw ? 1.0 : -1.0;
  const double near_face = hw + 0.5 * toward * tpl.wall_thickness, far_face = hw - 0.5 * toward * tpl.wall_thickness;
  const double corner_face = sensor.x() < -0.5 * tpl.side_length ? far_face : near_face;
  const double c = std::cos(pose.psi), sn = std::sin(pose.psi);
  const double lo = -0.5 * tpl.side_length - 1.5, hi = 0.5 * tpl.side_length;  // look up to 1.5 m past the end
  const std::size_t n = std::min(s.scan.count, s.ray_dir.size());
  double best = std::numeric_limits<double>::infinity();
  // A ray's ranges to the two face lines and its dock-frame x where it crosses the corner's.
  auto crossing = [&](std::size_t i, double& x, double& t_near, double& t_far) {
    const Vec2 d{c * s.ray_dir[i].x() + sn * s.ray_dir[i].y(), -sn * s.ray_dir[i].x() + c * s.ray_dir[i].y()};
    if (std::abs(d.y()) < 1e-9) return false;
    t_near = (near_face - sensor.y()) / d.y();
    t_far = (far_face - sensor.y()) / d.y();
    x = sensor.x() + (corner_face - sensor.y()) / d.y() * d.x();
    return t_near > 0.0 && x >= lo && x <= hi;
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    for (int dir = 0; dir < 2; ++dir) {  // the pair (i, i + 1) either way round
      const std::size_t a = dir ? i + 1 : i, b = dir ? i : i + 1;
      double xa, na, fa, xb, nb, fb;
      if (!crossing(a, xa, na, fa) || !crossing(b, xb, nb, fb) || xb >= xa) continue;
      const double ra = s.scan.ranges[a], rb = s.scan.ranges[b];
      const bool hit = std::isfinite(ra) && ra > na - 0.3 && ra < fa + 0.3;
      const bool past = !std::isfinite(rb) || rb >= s.scan.range_max || rb > fb + 0.3;
      if (hit && past) best = std::min(best, 0.5 * (xa + xb));
    }
  }
  return best;
}

/// The back wall's centre line (dock-frame x) from the median of the returns within 0.6 m of its
/// seen face and clear of the side walls (a pose fitted at a wrong length can be that far off along
/// the axis); nullopt when fewer than `min_points` lie there: the back is not in view.
std::optional<double> measuredBack(const ScoringScan& s, const Pose2& pose, const DockTemplate& tpl, int min_points) {
  const double ht = 0.5 * tpl.wall_thickness;
  const double toward = pose.toLocal(s.sensor).x() >= tpl.back_offset ? 1.0 : -1.0;
  const double face = tpl.back_offset + toward * ht;
  std::vector<double> xs;
  for (const Vec2& p : s.points.xy) {
    const Vec2 q = pose.toLocal(p);
    if (std::abs(q.x() - face) < 0.6 && std::abs(q.y()) <= tpl.half_width - 0.2) xs.push_back(q.x());
  }
  if (static_cast<int>(xs.size()) < min_points) return std::nullopt;
  std::nth_element(xs.begin(), xs.begin() + static_cast<std::ptrdiff_t>(xs.size() / 2), xs.end());
  return xs[xs.size() / 2] - toward * ht;
}

}  // namespace

DetectorConfig largestSlip(const DetectorConfig& cfg) {
  DetectorConfig out = cfg;
  out.dock = resized(cfg.dock, std::max(cfg.dock.half_width, cfg.size.max_half_width),
                     std::max(cfg.dock.side_length, cfg.size.max_side_length));
  const double diagonal = std::hypot(out.dock.side_length, 2.0 * out.dock.half_width + out.dock.wall_thickness);
  out.max_dock_extent = std::max(cfg.max_dock_extent, diagonal + 1.0);
  return out;
}

std::optional<LengthFromEnds> openEndLength(const ScoringScan& s, const Pose2& pose, const DockTemplate& tpl) {
  // The back wall where its returns are (checked first: the cheaper pass), and the outermost end:
  // centre + beta L = back, centre - L/2 = end.
  const std::optional<double> measured = measuredBack(s, pose, tpl, s.cfg.min_wall_points);
  if (!measured) return std::nullopt;
  const double end = std::min(openEndOn(s, pose, tpl, 0), openEndOn(s, pose, tpl, 1));
  if (!std::isfinite(end)) return std::nullopt;
  const double beta = tpl.side_length > 0.0 ? tpl.back_offset / tpl.side_length : 0.5;
  const double back = *measured;
  const SizeBounds& b = s.cfg.size;
  const double len = std::clamp((back - end) / (beta + 0.5), b.min_side_length, b.max_side_length);
  LengthFromEnds out;
  out.tpl = resized(tpl, tpl.half_width, len);
  out.pose = pose.compose(Pose2{back - out.tpl.back_offset, 0.0, 0.0});
  return out;
}

SizedChoice chooseSized(const ScanView& scan, const ScanPoints& points, const DetectorConfig& cfg,
                        const std::vector<SizedHypothesis>& hypotheses, ScoringBuffers& buffers, FitScratch& scratch) {
  SizedChoice out;
  const std::vector<SizeGroup> groups = groupBySize(hypotheses);
  std::vector<Candidate> candidates;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    DetectorConfig sized = cfg;
    sized.dock = groups[g].tpl;
    const ScoringScan view = scoringScan(scan, points, sized, buffers);
    for (RefinedPose& r : refineHypotheses(view, rankHypotheses(view, distinctPoses(groups[g].poses)), scratch)) {
      candidates.push_back({std::move(r), g});
    }
  }
  if (candidates.empty()) return out;
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.refined.score.value > b.refined.score.value; });
  const Candidate& best = candidates.front();
  for (std::size_t i = 1; i < candidates.size(); ++i) {
    if (!samePose(candidates[i].refined.pose, best.refined.pose)) {
      out.runner_up = candidates[i].refined.score.value;
      break;
    }
  }
  // Polish at the best group's size, fit the size with the pose, polish (with covariance) at it.
  DetectorConfig sized = cfg;
  sized.dock = groups[best.group].tpl;
  const RefinedPose polished = polishBest(scoringScan(scan, points, sized, buffers), best.refined, scratch);
  {
    const ScoringScan view = scoringScan(scan, points, sized, buffers);
    scratch.gathered.clear();
    gatherFitPoints(view, polished.pose, scratch.gathered);
    stridedSubset(scratch.gathered, cfg.max_fit_points, scratch.subset);
  }
  // Width with the pose, then the length from the ends and the back; twice, since a wrong length
  // pulls the pose fit along the axis.
  RefinedPose start = polished;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass > 0) {
      const ScoringScan view = scoringScan(scan, points, sized, buffers);
      scratch.gathered.clear();
      gatherFitPoints(view, start.pose, scratch.gathered);
      stridedSubset(scratch.gathered, cfg.max_fit_points, scratch.subset);
    }
    const SizeFit fit = fitDockSize(sized.dock, scratch.subset, cfg.mount.position(), start.pose, cfg.fit, cfg.size);
    sized.dock = fit.tpl;
    start.pose = fit.dock;
    const auto l = openEndLength(scoringScan(scan, points, sized, buffers), fit.dock, fit.tpl);
    if (!l) break;
    sized.dock = l->tpl;
    start.pose = l->pose;
    out.length_from_ends = true;
  }
  out.best = polishBest(scoringScan(scan, points, sized, buffers), start, scratch);
  out.tpl = sized.dock;
  out.found = true;
  return out;
}

}  // namespace berth::perception
