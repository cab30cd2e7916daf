// Stage 5b (refinement of the best hypotheses), the decision, and the world-frame output.
#include "berth/perception/detector_stages.hpp"

#include <algorithm>
#include <cmath>

namespace berth::perception {

std::vector<RefinedPose> refineHypotheses(const ScoringScan& s, const std::vector<ScoredPose>& ranked,
                                          FitScratch& scratch) {
  // A hypothesis built from one wall can be 0.3 m off along it and rank third before refinement.
  constexpr std::size_t kMaxRefined = 4;
  const DetectorConfig& cfg = s.cfg;
  std::vector<RefinedPose> refined;
  for (const auto& [sc0, h0] : ranked) {
    if (refined.size() >= kMaxRefined || sc0.inliers < 2 * cfg.min_wall_points || sc0.value < 0.1 * ranked.front().score.value) break;
    Pose2 h = h0;
    TemplateFit fit;
    for (int pass = 0; pass < 2; ++pass) {
      scratch.gathered.clear();
      gatherFitPoints(s, h, scratch.gathered);
      stridedSubset(scratch.gathered, cfg.max_fit_points / 4, scratch.subset);  // candidates: coarse; the final fit polishes
      TemplateFitConfig fc = cfg.fit;
      fc.covariance = false;
      fc.max_iterations = std::min(fc.max_iterations, 6);  // candidates start close; the final fit polishes
      fit = fitDockTemplate(cfg.dock, scratch.subset, s.sensor, h, fc);
      const bool moved = (fit.dock.position() - h.position()).norm() > 0.1 || std::abs(wrapAngle(fit.dock.psi - h.psi)) > 0.03;
      h = fit.dock;
      if (!moved) break;
    }
    bool dup = false;
    for (const RefinedPose& r : refined) {
      if (samePose(r.pose, h)) dup = true;
    }
    if (!dup) refined.push_back({h, fit, scoreHypothesis(s, h, true)});
  }
  std::sort(refined.begin(), refined.end(), [](const RefinedPose& a, const RefinedPose& b) { return a.score.value > b.score.value; });
  return refined;
}

RefinedPose polishBest(const ScoringScan& s, RefinedPose best, FitScratch& scratch) {
  scratch.gathered.clear();
  gatherFitPoints(s, best.pose, scratch.gathered);
  stridedSubset(scratch.gathered, s.cfg.max_fit_points, scratch.subset);
  best.fit = fitDockTemplate(s.cfg.dock, scratch.subset, s.sensor, best.pose, s.cfg.fit);
  best.pose = best.fit.dock;
  best.score = scoreHypothesis(s, best.pose, true);
  return best;
}

Decision decide(const RefinedPose& best, std::optional<double> runner_up_score, const DetectorConfig& cfg) {
  constexpr int kMinPartialPoints = 8, kMinGrazingPoints = 6;
  const HypothesisScore& sc = best.score;
  Decision d;
  int missing = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    // A wall counts as seen with min_wall_points inliers over min_wall_extent, or, where the
    // viewpoint lets it give fewer (seen at a grazing angle, partly occluded), with most of
    // what the ray-cast template says it can give (never fewer than kMinPartialPoints).
    const int pts = sc.wall_points[k], exp_pts = sc.expected_points[k];
    const double ext = sc.wall_extent[k];
    const bool full_wall = pts >= cfg.min_wall_points && ext >= cfg.min_wall_extent;
    const bool partial = exp_pts >= kMinPartialPoints &&
                         pts >= std::max(kMinPartialPoints, static_cast<int>(std::ceil(0.6 * exp_pts))) &&
                         ext >= std::max(0.3, 0.6 * sc.expected_extent[k]);
    // Seen only at a grazing angle (the template predicts fewer than min_wall_points non-grazing
    // returns): a few points spread over the full extent are all it can give.
    const bool grazing_wall = sc.expected_strong[k] < cfg.min_wall_points && pts >= kMinGrazingPoints &&
                              ext >= cfg.min_wall_extent;
    d.wall_visible[k] = full_wall || partial || grazing_wall;
    d.visible_walls += d.wall_visible[k];
    // A wall the template says is clearly in view but that returned (almost) nothing.
    missing += !d.wall_visible[k] && sc.expected_strong[k] >= cfg.min_wall_points;
  }
  static constexpr double kWallQuality[4] = {0.0, 0.25, 0.8, 1.0};
  const double q_walls = kWallQuality[d.visible_walls] * (missing ? 0.5 : 1.0);
  const double q_fit = std::clamp(1.0 - (best.fit.rms - 0.12) / 0.13, 0.0, 1.0);
  const double q_free = std::clamp(1.0 - 4.0 * sc.violations / std::max(1, sc.predicted), 0.0, 1.0);
  double q_amb = 1.0;
  if (runner_up_score && sc.value > 0) q_amb = std::clamp((sc.value - *runner_up_score) / (0.15 * sc.value), 0.0, 1.0);
  d.quality = q_walls * q_fit * q_free * q_amb;
  d.detected = d.visible_walls >= 2 && d.quality >= cfg.min_quality;
  return d;
}

void fillMeasurement(const RefinedPose& best, const Decision& decision, const Pose2& vessel, const DetectorConfig& cfg,
                     DockMeasurement& m) {
  m.quality = decision.quality;
  m.visible_walls = decision.visible_walls;
  m.num_points = best.score.inliers;
  m.fit_rms = best.fit.rms;
  m.detected = decision.detected;
  m.dock = vessel.compose(best.pose);
  m.entry = cfg.dock.entryPoint(m.dock);
  Eigen::Matrix3d Rw = Eigen::Matrix3d::Identity();
  Rw.topLeftCorner<2, 2>() << std::cos(vessel.psi), -std::sin(vessel.psi), std::sin(vessel.psi), std::cos(vessel.psi);
  m.covariance = Rw * best.fit.covariance * Rw.transpose();
  m.walls = dockWalls(cfg.dock, m.dock, vessel, cfg.footprint, &m.min_clearance);
  for (std::size_t k = 0; k < 3; ++k) {
    m.walls[k].num_points = best.score.wall_points[k];
    m.walls[k].visible = decision.wall_visible[k];
  }
}

}  // namespace berth::perception
