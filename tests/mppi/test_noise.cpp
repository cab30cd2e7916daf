#include "berth/mppi/tools/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace berth::mppi;

TEST(CounterNoise, MeanAndStdAreStandardNormal) {
  const auto key = CounterNoise::passKey(7, 3, 0);
  double sum[4] = {}, sum2[4] = {};
  long n = 0;
  Lane z[4];
  for (std::uint32_t step = 0; step < 64; ++step) {
    for (std::uint32_t k = 0; k < 4096; k += kLanes) {
      CounterNoise::normals4(key, k, step, z);
      for (int j = 0; j < 4; ++j) {
        sum[j] += z[j].cast<double>().sum();
        sum2[j] += z[j].cast<double>().square().sum();
      }
      n += kLanes;
    }
  }
  for (int j = 0; j < 4; ++j) {
    const double mean = sum[j] / n, sd = std::sqrt(sum2[j] / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 0.01) << "thruster " << j;  // 262144 draws: 5 sigma ~ 0.01
    EXPECT_NEAR(sd, 1.0, 0.01) << "thruster " << j;
  }
}

TEST(CounterNoise, TailFractionMatchesGaussian) {
  const auto key = CounterNoise::passKey(1, 1, 0);
  long beyond2 = 0, n = 0;
  Lane z[4];
  for (std::uint32_t k = 0; k < 65536; k += kLanes) {
    CounterNoise::normals4(key, k, 5, z);
    for (int j = 0; j < 4; ++j) beyond2 += (z[j].abs() > 2.0f).count();
    n += 4 * kLanes;
  }
  EXPECT_NEAR(double(beyond2) / n, 0.0455, 0.003);
}

TEST(CounterNoise, KeyedByCounterNotByCallOrder) {
  const auto key = CounterNoise::passKey(42, 10, 1);
  Lane a[4], b[4], c[4];
  CounterNoise::normals4(key, 16, 3, a);
  CounterNoise::normals4(key, 16, 3, b);  // same key, same values
  for (int j = 0; j < 4; ++j) EXPECT_TRUE((a[j] == b[j]).all());
  CounterNoise::normals4(key, 20, 3, c);  // sample 20 from a packet starting at 20 equals lane 4 above
  for (int j = 0; j < 4; ++j) EXPECT_EQ(a[j][4], c[j][0]);
  // Another cycle, iteration, step or seed changes the draw.
  Lane d[4];
  CounterNoise::normals4(CounterNoise::passKey(42, 11, 1), 16, 3, d);
  EXPECT_FALSE((a[0] == d[0]).all());
  CounterNoise::normals4(CounterNoise::passKey(42, 10, 2), 16, 3, d);
  EXPECT_FALSE((a[0] == d[0]).all());
  CounterNoise::normals4(key, 16, 4, d);
  EXPECT_FALSE((a[0] == d[0]).all());
  CounterNoise::normals4(CounterNoise::passKey(43, 10, 1), 16, 3, d);
  EXPECT_FALSE((a[0] == d[0]).all());
}

TEST(CounterNoise, ThrustersAreUncorrelated) {
  const auto key = CounterNoise::passKey(3, 0, 0);
  double s01 = 0, s02 = 0, s23 = 0;
  long n = 0;
  Lane z[4];
  for (std::uint32_t k = 0; k < 65536; k += kLanes) {
    CounterNoise::normals4(key, k, 0, z);
    s01 += (z[0] * z[1]).cast<double>().sum();
    s02 += (z[0] * z[2]).cast<double>().sum();
    s23 += (z[2] * z[3]).cast<double>().sum();
    n += kLanes;
  }
  EXPECT_NEAR(s01 / n, 0.0, 0.02);
  EXPECT_NEAR(s02 / n, 0.0, 0.02);
  EXPECT_NEAR(s23 / n, 0.0, 0.02);
}
