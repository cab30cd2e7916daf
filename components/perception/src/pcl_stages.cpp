// The one translation unit that includes PCL: kd-tree DBSCAN and RANSAC line fitting.
#include "pcl_stages.hpp"

#include "berth/perception/wall_fit.hpp"

#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_line.h>
#include <pcl/search/kdtree.h>

#include <deque>

namespace berth::perception {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::Ptr toCloud(const std::vector<Vec2>& pts) {
  Cloud::Ptr cloud(new Cloud);
  cloud->resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    (*cloud)[i] = pcl::PointXYZ(static_cast<float>(pts[i].x()), static_cast<float>(pts[i].y()), 0.0f);
  }
  return cloud;
}

/// PCL's line model with its sampler seeded by us (PCL fixes 12345 or the time otherwise).
class SeededLineModel : public pcl::SampleConsensusModelLine<pcl::PointXYZ> {
 public:
  SeededLineModel(const Cloud::ConstPtr& cloud, std::uint64_t seed)
      : pcl::SampleConsensusModelLine<pcl::PointXYZ>(cloud, false) {
    rng_alg_.seed(static_cast<unsigned>(seed ^ (seed >> 32)));
  }
};

}  // namespace

Clustering kdTreeDbscan(const std::vector<Vec2>& pts, const DbscanConfig& cfg) {
  Clustering out;
  const int n = static_cast<int>(pts.size());
  out.labels.assign(pts.size(), kNoise);
  if (n == 0) return out;
  auto cloud = toCloud(pts);
  pcl::search::KdTree<pcl::PointXYZ> tree(false);
  tree.setInputCloud(cloud);
  std::vector<std::vector<int>> nbrs(pts.size());
  std::vector<float> d2;
  const double r = cfg.eps * (1.0 + 1e-9);
  std::vector<char> core(pts.size(), 0);
  for (int i = 0; i < n; ++i) {
    tree.radiusSearch(i, r, nbrs[i], d2);
    // PCL works in float: keep exactly the pairs within eps in double.
    auto& v = nbrs[i];
    v.erase(std::remove_if(v.begin(), v.end(),
                           [&](int j) { return (pts[i] - pts[j]).squaredNorm() > cfg.eps * cfg.eps; }),
            v.end());
    core[i] = static_cast<int>(v.size()) >= cfg.min_points;
  }
  // Connected components of core points.
  std::vector<int> comp(pts.size(), -1);
  int ncomp = 0;
  std::deque<int> queue;
  for (int i = 0; i < n; ++i) {
    if (!core[i] || comp[i] >= 0) continue;
    comp[i] = ncomp;
    queue.push_back(i);
    while (!queue.empty()) {
      const int a = queue.front();
      queue.pop_front();
      for (int b : nbrs[a]) {
        if (core[b] && comp[b] < 0) {
          comp[b] = ncomp;
          queue.push_back(b);
        }
      }
    }
    ++ncomp;
  }
  std::vector<int> comp_label(static_cast<std::size_t>(ncomp), -1);
  for (int i = 0; i < n; ++i) {
    int c = comp[i];
    if (!core[i]) {
      double best = cfg.eps * cfg.eps;
      for (int j : nbrs[i]) {
        const double dd = (pts[i] - pts[j]).squaredNorm();
        if (core[j] && dd <= best) {
          best = dd;
          c = comp[j];
        }
      }
    }
    if (c < 0) continue;
    int& lab = comp_label[static_cast<std::size_t>(c)];
    if (lab < 0) lab = out.num_clusters++;
    out.labels[i] = lab;
  }
  return out;
}

std::optional<LineFit> ransacLine(const std::vector<Vec2>& pts, const RansacConfig& cfg) {
  if (pts.size() < 2) return std::nullopt;
  // PCL prints every degenerate sample and every failed fit to stderr (thousands of lines for one
  // scan of coincident points); a failed fit is an answer here (no line), which the detector
  // handles and reports, so PCL's console stays quiet.
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  auto cloud = toCloud(pts);
  auto model = std::make_shared<SeededLineModel>(cloud, cfg.seed);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, cfg.threshold);
  ransac.setMaxIterations(cfg.max_iterations);
  ransac.setProbability(cfg.probability);
  if (!ransac.computeModel()) return std::nullopt;
  Eigen::VectorXf coeff;
  ransac.getModelCoefficients(coeff);
  if (coeff.size() < 6) return std::nullopt;
  const Vec2 p0(coeff[0], coeff[1]);
  const Vec2 u(coeff[3], coeff[4]);
  if (u.norm() < 1e-9) return std::nullopt;
  LineFit fit;
  fit.line = Line2::throughPoint(p0, u);
  ransac.getInliers(fit.inliers);
  return fit;
}

}  // namespace berth::perception
