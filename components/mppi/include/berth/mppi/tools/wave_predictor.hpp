// Wave predictor: forecasts a periodic external force (waves) over the rollout horizon.
//
// The disturbance observer's estimate is a low-passed constant: right for a current or a steady
// wind, but waves push back and forth every few seconds, and a constant estimate of them lags
// by most of a period. Cancelling them needs thrust *before* the force arrives (the drives lag,
// and commands act only after the delays). This predictor fits each channel of the force the
// observer measures each control period (world-frame Fx, Fy and the yaw moment N) with an
// autoregressive model, as short-term wave and ship-motion prediction does,
//
//   d[n] = c + sum_{i=1..order} a_i d[n - i]
//
// (a sum of K sinusoids plus a constant obeys such a recursion exactly for order >= 2K), by
// exponentially forgotten, ridge-regularised least squares, and runs the recursion forward to
// the rollout steps' times: MPPI then plans against the force each step will meet. The samples
// must come every `dt` (a gap restarts the lags). Before `warmup` seconds of samples, and where
// the model cannot be solved, the forecast is the samples' forgotten mean (a constant, as the
// observer gives). Deterministic; no allocation per cycle after the first.
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace berth::mppi {

struct WavePredictorSettings {
  bool enabled = false;
  int order = 32;            ///< autoregressive order (lags)
  double dt = 0.1;           ///< s between samples (the control period)
  double memory = 20.0;      ///< s, time constant of the exponential forgetting
  double ridge = 1e-4;       ///< regularisation of the coefficients, relative to the data's power
  double warmup = 5.0;       ///< s of samples before the recursion is used (the mean only, before)
  double max_force = 5.0;    ///< N, clamp of |(Fx, Fy)| of a forecast
  double max_moment = 2.0;   ///< N m, clamp of |N|
};

class WavePredictor {
 public:
  explicit WavePredictor(WavePredictorSettings s = {});

  bool enabled() const { return s_.enabled; }
  const WavePredictorSettings& settings() const { return s_; }
  void reset();
  /// The force measured over the period centred on t (world-frame Fx, Fy, yaw moment N); t grows
  /// by `dt` per sample (a sample not after the last is ignored, a gap restarts the lags).
  void add(double t, double fx, double fy, double n);
  /// The forecast at time t (linear between the recursion's steps; at or before the last
  /// sample: the last sample); zero before any sample.
  std::array<double, 3> forecast(double t) const;
  /// The samples' forgotten mean (the slow part: current, wind); zero before any sample.
  std::array<double, 3> mean() const;
  /// Seconds of consecutive samples since the last reset or gap.
  double span() const { return have_ ? last_t_ - first_t_ : 0.0; }

 private:
  struct Channel {
    Eigen::MatrixXd normal;  ///< sum of w x x^T, x = (lags, 1)
    Eigen::VectorXd rhs;     ///< sum of w x y
    Eigen::VectorXd coef;    ///< (a_1..a_order, c)
    double mean_num = 0.0;   ///< forgotten sum of samples
    double power = 0.0;      ///< forgotten sum of squares
  };
  void solve() const;
  /// The recursion's values 1..steps after the last sample, into path_.
  void extend(int steps) const;

  WavePredictorSettings s_;
  mutable std::array<Channel, 3> ch_;  // the coefficients are solved lazily, in forecast()
  std::vector<std::array<double, 3>> lags_;  ///< the last `order` samples, newest last
  double weight_ = 0.0;       ///< forgotten count of samples (for the mean)
  double rows_weight_ = 0.0;  ///< forgotten count of regression rows
  bool have_ = false;
  double first_t_ = 0.0, last_t_ = 0.0;
  std::array<double, 3> last_{};
  mutable bool solved_ = true, use_model_ = false;
  mutable std::vector<std::array<double, 3>> path_;  ///< forecast steps 1.. after the last sample
  mutable Eigen::VectorXd x_;
};

}  // namespace berth::mppi
