#include "berth/mppi/tools/savitzky_golay.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <stdexcept>

namespace berth::mppi {

SavitzkyGolay::SavitzkyGolay(int window, int order) {
  if (window < 3 || window % 2 == 0 || order < 0 || order >= window) {
    throw std::invalid_argument("Savitzky-Golay: window must be odd >= 3 and order < window");
  }
  half_ = window / 2;
  // Centre-point coefficients: first row of (A^T A)^-1 A^T, A the Vandermonde matrix of offsets.
  Eigen::MatrixXd a(window, order + 1);
  for (int i = 0; i < window; ++i) {
    for (int j = 0; j <= order; ++j) a(i, j) = std::pow(double(i - half_), j);
  }
  const Eigen::MatrixXd pinv = (a.transpose() * a).inverse() * a.transpose();
  coef_.resize(window);
  for (int i = 0; i < window; ++i) coef_[i] = float(pinv(0, i));
}

void SavitzkyGolay::apply(float* x, int n, int stride, const float* past, float* scratch) const {
  if (half_ == 0 || n <= 0) return;
  float* padded = scratch;  // [half past | n values | half last]
  for (int i = 0; i < half_; ++i) padded[i] = past[i];
  for (int i = 0; i < n; ++i) padded[half_ + i] = x[i * stride];
  for (int i = 0; i < half_; ++i) padded[half_ + n + i] = x[(n - 1) * stride];
  const int w = 2 * half_ + 1;
  for (int i = 0; i < n; ++i) {
    float s = 0.0f;
    for (int k = 0; k < w; ++k) s += coef_[k] * padded[i + k];
    x[i * stride] = s;
  }
}

}  // namespace berth::mppi
