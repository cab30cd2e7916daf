// Wall segmentation and line fitting (stages 3, 4, 5a).
//
// - fitGmm: a Gaussian mixture of k full-covariance components fitted by EM (Eigen), initialised
//   by seeded k-means++ and a few Lloyd steps; fitGmmBic picks k in [k_min, k_max] by BIC, so a
//   view of two walls gets two components. Deterministic for a given seed.
// - Line2: a line in normal form  n·p = d  with n = (cos alpha, sin alpha), d >= 0. Never the
//   slope form: vertical walls are as good as any.
// - ransacLine: PCL's SampleConsensusModelLine + RandomSampleConsensus, seeded.
// - refineLine: robust least squares (Ceres, Huber loss) of the point-to-line distance.
#pragma once

#include "berth/core/geometry.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <vector>

namespace berth::perception {

struct Line2 {
  double alpha = 0.0;  ///< direction of the unit normal (rad)
  double d = 0.0;      ///< distance of the line from the origin (m), >= 0

  Vec2 normal() const { return {std::cos(alpha), std::sin(alpha)}; }
  /// Unit direction along the line (normal rotated by +90°).
  Vec2 direction() const { return {-std::sin(alpha), std::cos(alpha)}; }
  double signedDistance(const Vec2& p) const { return normal().dot(p) - d; }
  /// signedDistance with the normal's sine and cosine taken once, for loops over many points.
  struct Distance {
    Vec2 n;
    double d;
    double operator()(const Vec2& p) const { return n.dot(p) - d; }
  };
  Distance distance() const { return {normal(), d}; }
  /// The line through p with direction u (any length > 0); normalised so that d >= 0.
  static Line2 throughPoint(const Vec2& p, const Vec2& u);
  /// Normalises alpha into (-pi, pi] and d >= 0.
  static Line2 normalised(double alpha, double d);
};

struct GaussianMixture {
  std::vector<double> weights;
  std::vector<Vec2> means;
  std::vector<Eigen::Matrix2d> covariances;
  double log_likelihood = 0.0;  ///< total over the fitted points
  double bic = 0.0;
  int iterations = 0;

  int size() const { return static_cast<int>(weights.size()); }
  /// Index of the component with the highest responsibility for p.
  int classify(const Vec2& p) const;
};

struct GmmConfig {
  int max_iterations = 15;
  double tolerance = 1e-3;  ///< stop when the mean log-likelihood per point improves less
  double reg_covar = 1e-4;  ///< added to covariance diagonals (m^2), keeps them invertible
  std::uint64_t seed = 1;
};

/// Throws std::invalid_argument when k < 1 or there are fewer than k distinct points.
GaussianMixture fitGmm(const std::vector<Vec2>& points, int k, const GmmConfig& config);
GaussianMixture fitGmmBic(const std::vector<Vec2>& points, int k_min, int k_max, const GmmConfig& config);

struct RansacConfig {
  double threshold = 0.25;  ///< inlier distance (m)
  int max_iterations = 200;
  double probability = 0.99;
  std::uint64_t seed = 1;
};

struct LineFit {
  Line2 line;
  std::vector<int> inliers;  ///< indices into the input points
};

/// nullopt when fewer than 2 distinct points or no model was found.
std::optional<LineFit> ransacLine(const std::vector<Vec2>& points, const RansacConfig& config);

/// Robust (Huber, scale `loss_scale` m) least-squares refinement of `initial` on `points`.
Line2 refineLine(const std::vector<Vec2>& points, const Line2& initial, double loss_scale);

}  // namespace berth::perception
