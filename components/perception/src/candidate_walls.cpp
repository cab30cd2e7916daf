// Stages 2-5a of the detector: dock-sized candidate groups of clusters, and the walls of a group.
#include "berth/perception/detector_stages.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace berth::perception {
namespace {

/// A cluster's (or group's) bounding box and point count.
struct ClusterBox {
  Vec2 lo, hi;
  int count = 0;
  double diag() const { return (hi - lo).norm(); }
  double gap(const ClusterBox& o) const {
    const Vec2 d = (o.lo - hi).cwiseMax(lo - o.hi).cwiseMax(Vec2::Zero());
    return d.norm();
  }
};

/// Sorts v ascending. The positions along a wall of its points in ray order run nearly monotone
/// (range noise swaps neighbours): reversed if descending, then an insertion sort, which gives up
/// to std::sort past a few moves per value. The result is the one sorted order either way.
void sortNearlyMonotone(std::vector<double>& v) {
  const std::size_t n = v.size();
  if (n > 1 && v.front() > v.back()) std::reverse(v.begin(), v.end());
  std::size_t moves = 0;
  const std::size_t budget = 4 * n;
  for (std::size_t i = 1; i < n; ++i) {
    const double x = v[i];
    std::size_t j = i;
    for (; j > 0 && v[j - 1] > x; --j) {
      v[j] = v[j - 1];
      if (++moves > budget) {
        v[j - 1] = x;  // a permutation still; std::sort finishes
        std::sort(v.begin(), v.end());
        return;
      }
    }
    v[j] = x;
  }
}

std::vector<ClusterBox> clusterBoxes(const std::vector<Vec2>& points, const Clustering& clusters) {
  std::vector<ClusterBox> boxes(static_cast<std::size_t>(clusters.num_clusters),
                                ClusterBox{Vec2::Constant(1e18), Vec2::Constant(-1e18), 0});
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int l = clusters.labels[i];
    if (l < 0) continue;
    ClusterBox& b = boxes[static_cast<std::size_t>(l)];
    b.lo = b.lo.cwiseMin(points[i]);
    b.hi = b.hi.cwiseMax(points[i]);
    ++b.count;
  }
  return boxes;
}

/// GMM components -> a RANSAC line each -> measured on the whole group; the walls with enough
/// inliers.
std::vector<FoundWall> wallPerComponent(const std::vector<Vec2>& group, const GaussianMixture& gmm,
                                        const DetectorConfig& cfg, WallScratch& s) {
  std::vector<int> lab(s.sub.size());
  for (std::size_t i = 0; i < s.sub.size(); ++i) lab[i] = gmm.classify(s.sub[i]);
  std::vector<FoundWall> walls;
  for (int k = 0; k < gmm.size(); ++k) {
    s.component.clear();
    for (std::size_t i = 0; i < s.sub.size(); ++i) {
      if (lab[i] == k) s.component.push_back(s.sub[i]);
    }
    if (s.component.size() < 6) continue;
    RansacConfig rc = cfg.ransac;
    rc.seed = cfg.seed * 31 + static_cast<std::uint64_t>(k);
    const auto lf = ransacLine(s.component, rc);
    if (!lf) continue;
    const FoundWall fw = measureWall(lf->line, group, cfg, s);
    if (fw.count >= cfg.min_wall_points) walls.push_back(fw);
  }
  return walls;
}

/// Drops duplicates (two components on one wall, or a line across another's noise): a wall must
/// keep enough inliers that no stronger wall already explains.
std::vector<FoundWall> distinctWalls(const std::vector<Vec2>& group, std::vector<FoundWall> walls,
                                     const DetectorConfig& cfg) {
  std::sort(walls.begin(), walls.end(), [](const FoundWall& a, const FoundWall& b) { return a.count > b.count; });
  std::vector<FoundWall> uniq;
  std::vector<Line2::Distance> taken_by;  // uniq's lines
  for (const FoundWall& fw : walls) {
    int own = 0;
    const auto dist = fw.line.distance();
    for (const Vec2& p : group) {
      if (std::abs(dist(p)) >= cfg.ransac.threshold) continue;
      bool taken = false;
      for (const auto& u : taken_by) taken = taken || std::abs(u(p)) < cfg.ransac.threshold;
      own += !taken;
    }
    if (own >= std::max(cfg.min_wall_points, fw.count / 2)) uniq.push_back(fw), taken_by.push_back(dist);
  }
  return uniq;
}

}  // namespace

void stridedSubset(const std::vector<Vec2>& v, int max, std::vector<Vec2>& out) {
  out.clear();
  if (static_cast<int>(v.size()) <= max) {
    out = v;
    return;
  }
  const double step = static_cast<double>(v.size()) / max;
  for (int i = 0; i < max; ++i) out.push_back(v[static_cast<std::size_t>(i * step)]);
}

std::vector<ClusterGroup> candidateGroups(const std::vector<Vec2>& points, const Clustering& clusters,
                                          const DetectorConfig& cfg) {
  const std::vector<ClusterBox> boxes = clusterBoxes(points, clusters);
  std::vector<int> cand;
  for (int c = 0; c < clusters.num_clusters; ++c) {
    const ClusterBox& b = boxes[static_cast<std::size_t>(c)];
    if (b.count >= cfg.min_cluster_points && b.diag() <= cfg.max_dock_extent) cand.push_back(c);
  }
  std::vector<ClusterGroup> groups;
  for (int c : cand) groups.push_back({c});
  std::vector<char> used(cand.size(), 0);
  for (std::size_t i = 0; i < cand.size(); ++i) {
    if (used[i]) continue;
    ClusterGroup g{cand[i]};
    ClusterBox gb = boxes[static_cast<std::size_t>(cand[i])];
    for (std::size_t j = i + 1; j < cand.size(); ++j) {
      if (used[j]) continue;
      const ClusterBox& b = boxes[static_cast<std::size_t>(cand[j])];
      ClusterBox u{gb.lo.cwiseMin(b.lo), gb.hi.cwiseMax(b.hi), gb.count + b.count};
      if (gb.gap(b) <= cfg.merge_gap && u.diag() <= cfg.max_dock_extent) {
        g.push_back(cand[j]);
        gb = u;
        used[j] = 1;
      }
    }
    if (g.size() > 1) groups.push_back(std::move(g));
  }
  return groups;
}

void groupPoints(const std::vector<Vec2>& points, const std::vector<int>& labels, const ClusterGroup& group,
                 std::vector<Vec2>& out) {
  out.clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::find(group.begin(), group.end(), labels[i]) != group.end()) out.push_back(points[i]);
  }
}

bool isStraightQuay(const std::vector<Vec2>& group, const DockTemplate& tpl) {
  Vec2 mean = Vec2::Zero();
  for (const Vec2& p : group) mean += p;
  mean /= static_cast<double>(group.size());
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (const Vec2& p : group) C += (p - mean) * (p - mean).transpose();
  C /= static_cast<double>(group.size());
  const double half_tr = 0.5 * (C(0, 0) + C(1, 1));
  const double disc = std::hypot(0.5 * (C(0, 0) - C(1, 1)), C(0, 1));
  const double minor = std::sqrt(std::max(0.0, half_tr - disc));
  const double major = std::sqrt(std::max(0.0, half_tr + disc));
  // A uniform segment of length l has a standard deviation l / sqrt(12) along it.
  return minor < 0.2 && major * std::sqrt(12.0) > tpl.side_length + 1.0;
}

FoundWall measureWall(const Line2& line, const std::vector<Vec2>& group, const DetectorConfig& cfg,
                      WallScratch& s) {
  s.inliers.clear();
  const auto dist = line.distance();
  for (const Vec2& p : group) {
    if (std::abs(dist(p)) < cfg.ransac.threshold) s.inliers.push_back(p);
  }
  FoundWall fw{line, Vec2::Zero(), Vec2::Zero(), 0};
  if (static_cast<int>(s.inliers.size()) < cfg.min_wall_points) return fw;
  const Vec2 u = line.direction();
  std::vector<double>& along = s.along;
  along.clear();
  for (const Vec2& p : s.inliers) along.push_back(u.dot(p));
  sortNearlyMonotone(along);
  std::size_t bs = 0, be = 0, start = 0;  // the longest run [bs, be), the current one from start
  for (std::size_t i = 1; i <= along.size(); ++i) {
    if (i == along.size() || along[i] - along[i - 1] > 1.0) {
      if (i - start > be - bs) {
        bs = start;
        be = i;
      }
      start = i;
    }
  }
  const Vec2 foot = line.d * line.normal();
  fw.a = foot + along[bs] * u;
  fw.b = foot + along[be - 1] * u;
  fw.count = static_cast<int>(be - bs);
  return fw;
}

std::vector<FoundWall> findWalls(const std::vector<Vec2>& group, const DetectorConfig& cfg, WallScratch& s) {
  stridedSubset(group, cfg.gmm_max_points, s.sub);
  GaussianMixture gmm;
  try {
    gmm = fitGmmBic(s.sub, 2, 3, cfg.gmm);
  } catch (const std::invalid_argument&) {
    return {};
  }
  std::vector<FoundWall> walls = distinctWalls(group, wallPerComponent(group, gmm, cfg, s), cfg);
  // Stage 5a on the distinct walls only: Huber refinement on the inliers, then re-measured.
  for (FoundWall& fw : walls) {
    measureWall(fw.line, group, cfg, s);
    stridedSubset(s.inliers, cfg.line_max_points, s.refine_points);
    const Line2 line = refineLine(s.refine_points, fw.line, cfg.line_loss_scale);
    const FoundWall rf = measureWall(line, group, cfg, s);
    if (rf.count >= cfg.min_wall_points) fw = rf;
  }
  return walls;
}

}  // namespace berth::perception
