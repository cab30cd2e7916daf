#include "berth/mppi/tools/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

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

namespace {
// Bit-for-bit comparison of cosSinLanes with Eigen's .cos() and .sin() on one lane.
int countMismatches(const Lane& x) {
  Lane c, s;
  cosSinLanes(x, c, s);
  const Lane ce = x.cos(), se = x.sin();
  int bad = 0;
  for (int l = 0; l < kLanes; ++l) {
    bad += std::memcmp(&c[l], &ce[l], sizeof(float)) != 0;
    bad += std::memcmp(&s[l], &se[l], sizeof(float)) != 0;
  }
  return bad;
}
}  // namespace

TEST(LanesTrig, CosSinEqualsEigensCosAndSinBitForBit) {
  // Headings of rollouts and Box-Muller angles, then wide and huge arguments and the odd values.
  std::uint32_t h = 12345;
  int bad = 0, lanes = 0;
  for (const float range : {7.0f, 40.0f, 1.0e3f, 1.0e5f, 3.0e5f, 1.0e9f}) {
    for (int i = 0; i < 4000; ++i, ++lanes) {
      Lane x;
      for (int l = 0; l < kLanes; ++l) {
        h = hash32(h + 1);
        x[l] = (float(h >> 8) * (1.0f / 16777216.0f) * 2.0f - 1.0f) * range;
      }
      bad += countMismatches(x);
    }
  }
  const float odd[] = {0.0f, -0.0f, 1.5707964f, -1.5707964f, 3.1415927f, 6.2831855f, 1e-40f, -1e-30f,
                       71476.0625f, 71476.06f, 117435.99f, 2e5f, INFINITY, -INFINITY, NAN, 1e-3f};
  Lane x;
  for (int l = 0; l < kLanes; ++l) x[l] = odd[l];
  bad += countMismatches(x);
  for (int l = 0; l < kLanes; ++l) x[l] = odd[l % 8];  // no huge one: the shared path on the odd values
  bad += countMismatches(x);
  EXPECT_EQ(bad, 0) << "of " << 2 * kLanes * (lanes + 2) << " values";
  // It computes: a cosine and sine in the right quadrant.
  x = Lane::LinSpaced(-3.0f, 3.0f);
  Lane c, s;
  cosSinLanes(x, c, s);
  EXPECT_LT(((c - x.cos()).abs().maxCoeff()), 1e-6f);
  EXPECT_NEAR(c[0], std::cos(-3.0f), 1e-6f);
  EXPECT_NEAR(s[kLanes - 1], std::sin(3.0f), 1e-6f);
}
