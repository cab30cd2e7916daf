#include "berth/mppi/tools/wave_predictor.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace berth::mppi {

WavePredictor::WavePredictor(WavePredictorSettings s) : s_(s) {
  s_.order = std::max(s_.order, 1);
  s_.dt = s_.dt > 0.0 ? s_.dt : 0.1;
  const int n = s_.order + 1;
  for (auto& c : ch_) {
    c.normal.resize(n, n);
    c.rhs.resize(n);
    c.coef.resize(n);
  }
  x_.resize(n);
  lags_.reserve(std::size_t(s_.order) + 1);
  reset();
}

void WavePredictor::reset() {
  for (auto& c : ch_) {
    c.normal.setZero();
    c.rhs.setZero();
    c.coef.setZero();
    c.mean_num = c.power = 0.0;
  }
  lags_.clear();
  path_.clear();
  weight_ = rows_weight_ = 0.0;
  have_ = false;
  first_t_ = last_t_ = 0.0;
  last_ = {0.0, 0.0, 0.0};
  solved_ = true;
  use_model_ = false;
}

void WavePredictor::add(double t, double fx, double fy, double n) {
  if (!std::isfinite(t) || !std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(n)) return;
  if (have_ && t <= last_t_ + 1e-9) return;  // out of order or repeated: ignored
  const std::array<double, 3> y{fx, fy, n};
  if (have_ && std::abs(t - last_t_ - s_.dt) > 0.25 * s_.dt) {  // a gap: the lags no longer line up
    lags_.clear();
    first_t_ = t;
  }
  const double forget = have_ ? std::exp(-(t - last_t_) / std::max(s_.memory, 1e-3)) : 1.0;
  if (!have_ || lags_.empty()) first_t_ = t;
  have_ = true;
  last_t_ = t;
  last_ = y;
  weight_ = weight_ * forget + 1.0;
  const bool row = int(lags_.size()) == s_.order;
  if (row) rows_weight_ = rows_weight_ * forget + 1.0;
  for (int c = 0; c < 3; ++c) {
    Channel& k = ch_[std::size_t(c)];
    k.mean_num = k.mean_num * forget + y[std::size_t(c)];
    k.power = k.power * forget + y[std::size_t(c)] * y[std::size_t(c)];
    k.normal *= forget;
    k.rhs *= forget;
    if (!row) continue;
    for (int i = 0; i < s_.order; ++i) x_[i] = lags_[lags_.size() - 1 - std::size_t(i)][std::size_t(c)];
    x_[s_.order] = 1.0;
    k.normal.selfadjointView<Eigen::Lower>().rankUpdate(x_);
    k.rhs.noalias() += x_ * y[std::size_t(c)];
  }
  if (row) lags_.erase(lags_.begin());
  lags_.push_back(y);
  solved_ = false;
}

void WavePredictor::solve() const {
  solved_ = true;
  path_.clear();
  use_model_ = span() >= s_.warmup && int(lags_.size()) == s_.order && rows_weight_ > 2.0 * (s_.order + 1);
  if (!use_model_) return;
  for (auto& k : ch_) {
    Eigen::MatrixXd a = k.normal.selfadjointView<Eigen::Lower>();
    // Ridge on the lag coefficients, scaled to the channel's power (a silent channel stays 0).
    const double scale = std::max(k.power / std::max(weight_, 1e-12), 1e-12) * rows_weight_;
    a.diagonal().head(s_.order).array() += s_.ridge * scale;
    a(s_.order, s_.order) += 1e-9 * rows_weight_;
    k.coef = a.ldlt().solve(k.rhs);
    if (!k.coef.allFinite()) k.coef.setZero(), k.coef[s_.order] = k.mean_num / std::max(weight_, 1e-12);
  }
}

void WavePredictor::extend(int steps) const {
  const int p = s_.order;
  while (int(path_.size()) < steps) {
    std::array<double, 3> next{};
    const int m = int(path_.size());  // computing step m + 1
    for (int c = 0; c < 3; ++c) {
      const Eigen::VectorXd& a = ch_[std::size_t(c)].coef;
      double v = a[p];
      for (int i = 1; i <= p; ++i) {
        const int back = m + 1 - i;  // index into path_ if >= 1, else into lags_
        const double y = back >= 1 ? path_[std::size_t(back - 1)][std::size_t(c)]
                                   : lags_[lags_.size() - 1 - std::size_t(-back)][std::size_t(c)];
        v += a[i - 1] * y;
      }
      next[std::size_t(c)] = v;
    }
    // Bounded: an unstable fit must not run away over the horizon.
    const double mag = std::hypot(next[0], next[1]);
    if (mag > s_.max_force) next[0] *= s_.max_force / mag, next[1] *= s_.max_force / mag;
    next[2] = std::clamp(next[2], -s_.max_moment, s_.max_moment);
    path_.push_back(next);
  }
}

std::array<double, 3> WavePredictor::mean() const {
  std::array<double, 3> m{0.0, 0.0, 0.0};
  if (!have_) return m;
  for (int c = 0; c < 3; ++c) m[std::size_t(c)] = ch_[std::size_t(c)].mean_num / std::max(weight_, 1e-12);
  return m;
}

std::array<double, 3> WavePredictor::forecast(double t) const {
  if (!have_) return {0.0, 0.0, 0.0};
  if (!solved_) solve();
  std::array<double, 3> out;
  if (!use_model_) {
    out = mean();
  } else {
    const double s = (t - last_t_) / s_.dt;
    if (s <= 0.0) {
      out = last_;
    } else {
      const int hi = int(std::ceil(s - 1e-9));
      extend(hi);
      const double f = s - (hi - 1);
      const std::array<double, 3>& b = path_[std::size_t(hi - 1)];
      const std::array<double, 3>& a = hi >= 2 ? path_[std::size_t(hi - 2)] : last_;
      for (int c = 0; c < 3; ++c) out[std::size_t(c)] = a[std::size_t(c)] + f * (b[std::size_t(c)] - a[std::size_t(c)]);
    }
  }
  const double mag = std::hypot(out[0], out[1]);
  if (mag > s_.max_force) out[0] *= s_.max_force / mag, out[1] *= s_.max_force / mag;
  out[2] = std::clamp(out[2], -s_.max_moment, s_.max_moment);
  return out;
}

}  // namespace berth::mppi
