// The total least squares line of a point set, in closed form from its scatter matrix (internal to
// berth_perception_lib): the wall faces' fit (berth_survey.cpp) and the quay line's
// (alongside_finder.cpp). Closed form rather than Eigen's SelfAdjointEigenSolver: the same line,
// and no Eigen decomposition code (whose AVX-512 paths draw GCC 12's -Wmaybe-uninitialized
// false positives) in the translation units that use it.
#pragma once

#include "berth/core/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace berth::perception::tls {

/// The scatter [[sxx, sxy], [sxy, syy]] of points about their mean, decomposed.
struct Axes {
  Vec2 normal;    ///< unit, across the line (the smaller eigenvalue's eigenvector)
  double across;  ///< the smaller eigenvalue: the sum of squared distances to the line
  double along;   ///< the larger one
};

inline Axes fromScatter(double sxx, double sxy, double syy) {
  // The major axis at 0.5 atan2(2 sxy, sxx - syy), the eigenvalues the mean plus or minus the radius.
  const double theta = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  const double mean = 0.5 * (sxx + syy), radius = std::hypot(0.5 * (sxx - syy), sxy);
  return {Vec2(-std::sin(theta), std::cos(theta)), std::max(0.0, mean - radius), std::max(0.0, mean + radius)};
}

}  // namespace berth::perception::tls
