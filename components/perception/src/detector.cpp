// DockDetector: the stages of detector_stages.hpp called in order, with the detector's buffers.
#include "berth/perception/detector.hpp"

#include "berth/perception/detector_stages.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

namespace berth::perception {

struct DockDetector::Work {
  ScanPoints points;
  std::vector<Vec2> group;
  WallScratch walls;
  ScoringBuffers scoring;
  FitScratch fit;
};

DockDetector::DockDetector(DetectorConfig config)
    : config_(std::move(config)), resolved_(config_), work_(std::make_unique<Work>()) {}
DockDetector::~DockDetector() = default;
DockDetector::DockDetector(DockDetector&&) noexcept = default;
DockDetector& DockDetector::operator=(DockDetector&&) noexcept = default;
const ScanPoints& DockDetector::lastPoints() const { return work_->points; }

std::array<DockWall, 3> dockWalls(const DockTemplate& tpl, const Pose2& dock, const Pose2& vessel,
                                  const Footprint& footprint, double* min_clearance) {
  std::array<DockWall, 3> out{};
  const auto segs = tpl.walls(dock);
  const auto corners = footprint.corners(vessel);
  double mc = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    DockWall& w = out[static_cast<std::size_t>(k)];
    w.role = static_cast<WallRole>(k);
    w.segment = segs[static_cast<std::size_t>(k)];
    double c = std::numeric_limits<double>::infinity();
    for (const Vec2& p : corners) c = std::min(c, w.segment.distanceTo(p));
    w.clearance = std::max(0.0, c - 0.5 * tpl.wall_thickness);
    mc = std::min(mc, w.clearance);
  }
  if (min_clearance) *min_clearance = mc;
  return out;
}

DetectorConfig forScanResolution(const DetectorConfig& c, double angle_increment) {
  const double inc = std::abs(angle_increment);
  if (!(c.reference_resolution > 0.0) || !(inc > 0.0)) return c;
  const double s = c.reference_resolution / inc;
  if (s >= 0.999) return c;  // as dense as the reference (float rounding of 2 pi / n included) or denser
  const auto scaled = [s](int n, int floor) {
    return std::min(n, std::max(floor, static_cast<int>(std::lround(static_cast<double>(n) * s))));
  };
  DetectorConfig out = c;
  out.dbscan.min_points = scaled(c.dbscan.min_points, 3);
  out.min_cluster_points = scaled(c.min_cluster_points, 8);
  out.min_wall_points = scaled(c.min_wall_points, 5);
  return out;
}

DockMeasurement DockDetector::detect(const ScanView& scan, const Pose2& vessel) {
  const auto t0 = std::chrono::steady_clock::now();
  if (scan.angle_increment != resolved_increment_) {
    resolved_ = forScanResolution(config_, scan.angle_increment);
    resolved_increment_ = scan.angle_increment;
  }
  const DetectorConfig& cfg = resolved_;
  Work& w = *work_;
  DockMeasurement m;
  auto finish = [&]() {
    m.processing_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return m;
  };

  if (scanGeometryProblem(scan)) return finish();  // the node reports what is wrong
  if (!vessel.finite()) return finish();
  scanToPoints(scan, cfg.mount, cfg.max_range, w.points);
  const auto& P = w.points.xy;
  m.scan_points = static_cast<int>(P.size());
  if (static_cast<int>(P.size()) < std::max(cfg.dbscan.min_points, 2 * cfg.min_wall_points)) return finish();

  const Clustering clusters = dbscan(P, cfg.dbscan);
  m.clusters = clusters.num_clusters;
  std::vector<Pose2> hyps;
  std::vector<SizedHypothesis> sized;
  // The size search groups clusters as large as its largest slip (and a quay is longer than that).
  const DetectorConfig grouping = cfg.estimate_size ? largestSlip(cfg) : DetectorConfig{};
  const DetectorConfig& gc = cfg.estimate_size ? grouping : cfg;
  for (const ClusterGroup& g : candidateGroups(P, clusters, gc)) {
    groupPoints(P, clusters.labels, g, w.group);
    if (static_cast<int>(w.group.size()) < 2 * cfg.min_wall_points || isStraightQuay(w.group, gc.dock)) continue;
    const std::vector<FoundWall> walls = findWalls(w.group, cfg, w.walls);
    for (const FoundWall& fw : walls) m.observed_walls.push_back({vessel.toParent(fw.a), vessel.toParent(fw.b)});
    if (cfg.estimate_size) {
      const std::vector<SizedHypothesis> group_sized = sizedHypotheses(walls, cfg);
      sized.insert(sized.end(), group_sized.begin(), group_sized.end());
      continue;
    }
    const std::vector<Pose2> group_hyps = poseHypotheses(walls, cfg);
    hyps.insert(hyps.end(), group_hyps.begin(), group_hyps.end());
  }
  if (cfg.estimate_size) {
    m.hypotheses = static_cast<int>(sized.size());
    const SizedChoice c = chooseSized(scan, w.points, cfg, sized, w.scoring, w.fit);
    if (!c.found) return finish();
    DetectorConfig at = cfg;
    at.dock = c.tpl;
    fillMeasurement(c.best, decide(c.best, c.runner_up, at), vessel, at, m);
    m.tpl = c.tpl;
    m.size_measured = m.detected && c.length_from_ends && m.visible_walls == 3;
    return finish();
  }
  hyps = distinctPoses(hyps);
  m.hypotheses = static_cast<int>(hyps.size());
  if (hyps.empty()) return finish();

  const ScoringScan scoring = scoringScan(scan, w.points, cfg, w.scoring);
  const std::vector<RefinedPose> refined = refineHypotheses(scoring, rankHypotheses(scoring, hyps), w.fit);
  if (refined.empty()) return finish();
  const RefinedPose best = polishBest(scoring, refined[0], w.fit);
  const auto runner_up = refined.size() > 1 ? std::optional<double>(refined[1].score.value) : std::nullopt;
  fillMeasurement(best, decide(best, runner_up, cfg), vessel, cfg, m);
  m.tpl = cfg.dock;
  return finish();
}

}  // namespace berth::perception
