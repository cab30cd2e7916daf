// WavePredictor: the forecast of a periodic disturbance that the rollouts meet (waves).
#include "berth/mppi/tools/wave_predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace berth::mppi {
namespace {

// Three sinusoids of 0.5 N at 0.8, 1.0 and 1.2 times a 3 s period (the simulator's waves), with
// fixed phases, along 45 degrees, plus a steady 0.3 N current in x.
struct Waves {
  double phase[3] = {0.4, 2.1, 4.4};
  std::array<double, 3> at(double t) const {
    double along = 0.0, yaw = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double w = 2.0 * std::numbers::pi / (3.0 * (0.8 + 0.2 * k));
      along += 0.5 * std::sin(w * t + phase[k]);
      yaw += 0.05 * std::sin(w * t + phase[k] + 1.0);
    }
    return {0.3 + along * std::cos(0.785), along * std::sin(0.785), yaw};
  }
};

// RMS forecast error (Fx, Fy) `lead` seconds ahead over [60, 90] s, fed every 0.1 s with noise of `sigma`.
double rmsError(const WavePredictor& proto, double lead, double sigma, double* rms_signal = nullptr) {
  WavePredictor p = proto;
  Waves w;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  double e2 = 0.0, s2 = 0.0;
  int n = 0;
  for (int i = 0; i <= 900; ++i) {
    const double t = 0.1 * i;
    const auto d = w.at(t);
    p.add(t, d[0] + sigma * noise(rng), d[1] + sigma * noise(rng), d[2] + 0.1 * sigma * noise(rng));
    if (t < 60.0) continue;
    const auto f = p.forecast(t + lead);
    const auto truth = w.at(t + lead);
    e2 += std::pow(f[0] - truth[0], 2) + std::pow(f[1] - truth[1], 2);
    s2 += std::pow(truth[0] - 0.3, 2) + std::pow(truth[1], 2);
    ++n;
  }
  if (rms_signal) *rms_signal = std::sqrt(s2 / n);
  return std::sqrt(e2 / n);
}

WavePredictorSettings on() {
  WavePredictorSettings s;
  s.enabled = true;
  return s;
}

TEST(WavePredictor, ForecastsThreeSinusoidsAheadOverTheHorizon) {
  const WavePredictor p(on());
  double signal = 0.0;
  const double e03 = rmsError(p, 0.3, 0.0, &signal), e1 = rmsError(p, 1.0, 0.0), e3 = rmsError(p, 3.0, 0.0);
  EXPECT_GT(signal, 0.4);  // the waves' own RMS force
  EXPECT_LT(e03, 0.1 * signal) << "0.3 s ahead";
  EXPECT_LT(e1, 0.1 * signal) << "1 s ahead";
  EXPECT_LT(e3, 0.2 * signal) << "3 s ahead";
}

TEST(WavePredictor, NoisySamplesStillForecastBetterThanHoldingTheLastSample) {
  const WavePredictor p(on());
  double signal = 0.0;
  const double e = rmsError(p, 0.5, 0.1, &signal);  // 0.1 N of white noise per sample
  EXPECT_LT(e, 0.35 * signal);
  WavePredictorSettings hold = on();
  hold.warmup = 1e9;  // never the recursion: the forgotten mean, as the observer gives
  EXPECT_GT(rmsError(WavePredictor(hold), 0.5, 0.1), 0.9 * signal);
}

TEST(WavePredictor, AGapInTheSamplesRestartsTheRecursion) {
  WavePredictor p(on());
  Waves w;
  for (int i = 0; i <= 300; ++i) {
    const auto d = w.at(0.1 * i);
    p.add(0.1 * i, d[0], d[1], d[2]);
  }
  EXPECT_NEAR(p.span(), 30.0, 1e-9);
  const auto d = w.at(32.0);
  p.add(32.0, d[0], d[1], d[2]);  // 2 s later: the lags no longer line up
  EXPECT_EQ(p.span(), 0.0);
  const auto f = p.forecast(33.0), m = p.mean();
  EXPECT_EQ(f, m);  // the mean until the warmup has passed again
}

TEST(WavePredictor, ASteadyForceIsForecastAsItselfWithoutOscillation) {
  WavePredictor p(on());
  for (int i = 0; i <= 300; ++i) p.add(0.1 * i, 0.7, -0.2, 0.05);
  for (double lead : {0.0, 1.3, 4.7}) {
    const auto f = p.forecast(30.0 + lead);
    EXPECT_NEAR(f[0], 0.7, 0.02);
    EXPECT_NEAR(f[1], -0.2, 0.02);
    EXPECT_NEAR(f[2], 0.05, 0.005);
  }
}

TEST(WavePredictor, BeforeTheWarmupOnlyTheMeanAndResetForgets) {
  WavePredictor p(on());
  EXPECT_EQ(p.forecast(1.0), (std::array<double, 3>{0.0, 0.0, 0.0}));
  Waves w;
  for (int i = 0; i < 30; ++i) {  // 2.9 s < warmup 5 s
    const auto d = w.at(0.1 * i);
    p.add(0.1 * i, d[0], d[1], d[2]);
  }
  const auto a = p.forecast(3.0), b = p.forecast(4.5);
  EXPECT_EQ(a, b);  // constant
  p.reset();
  EXPECT_EQ(p.span(), 0.0);
  EXPECT_EQ(p.forecast(3.0), (std::array<double, 3>{0.0, 0.0, 0.0}));
}

TEST(WavePredictor, ClampsTheForecastAndIgnoresBadSamples) {
  WavePredictorSettings s = on();
  s.max_force = 1.0;
  s.max_moment = 0.1;
  WavePredictor p(s);
  for (int i = 0; i <= 100; ++i) p.add(0.1 * i, 30.0, 40.0, 9.0);
  p.add(10.5, std::nan(""), 0.0, 0.0);
  p.add(5.0, -100.0, 0.0, 0.0);  // back in time: ignored
  const auto f = p.forecast(11.0);
  EXPECT_NEAR(std::hypot(f[0], f[1]), 1.0, 1e-9);
  EXPECT_NEAR(f[0] / f[1], 0.75, 1e-6);
  EXPECT_DOUBLE_EQ(f[2], 0.1);
}

}  // namespace
}  // namespace berth::mppi
