// Savitzky-Golay smoothing of a control sequence: a least-squares polynomial of `order` over a
// centred window of `window` points. The past (already applied commands) pads the front, the
// last value pads the end.
#pragma once

#include <vector>

namespace berth::mppi {

class SavitzkyGolay {
 public:
  SavitzkyGolay() = default;
  SavitzkyGolay(int window, int order);
  int halfWindow() const { return half_; }
  /// Smooths `x` (n values, stride `stride`) in place; `past[0..half)` are the values before
  /// x[0], oldest first. `scratch` must hold n + 2*half floats.
  void apply(float* x, int n, int stride, const float* past, float* scratch) const;
  const std::vector<float>& coefficients() const { return coef_; }

 private:
  int half_ = 0;
  std::vector<float> coef_;
};

}  // namespace berth::mppi
