// DeadbandCompensator: commands rounded to what a drive with a dead-band can deliver, the
// rounding error carried so the delivered thrust averages the command.
#include "berth/mppi/tools/deadband_compensator.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace berth::mppi {
namespace {

// What berth_sim's drive delivers for a command (realism.thrusters.deadband, gain 1).
double delivered(double command, double deadband) { return std::abs(command) < deadband ? 0.0 : command; }

TEST(DeadbandCompensator, InactiveLeavesTheCommandsAlone) {
  DeadbandCompensator c(0.0);
  EXPECT_FALSE(c.active());
  const Thrusts u{0.01, -0.2, 3.0, 0.0};
  EXPECT_EQ(c.apply(u), u);
}

TEST(DeadbandCompensator, EveryCommandIsZeroOrAtLeastTheDeadbandAndLargeOnesPassThrough) {
  DeadbandCompensator c(0.3);
  for (int i = 0; i < 200; ++i) {
    const Thrusts u{0.05 * std::sin(0.1 * i), 0.29, -0.31, 2.0 * std::cos(0.05 * i)};
    const Thrusts out = c.apply(u);
    for (int j = 0; j < 4; ++j) {
      EXPECT_TRUE(out[j] == 0.0 || std::abs(out[j]) >= 0.3 - 1e-12) << out[j];
      if (std::abs(u[j]) >= 0.3) EXPECT_EQ(out[j], u[j]);
    }
  }
}

TEST(DeadbandCompensator, TheDeliveredThrustAveragesTheCommand) {
  // A steady 0.1 N behind a 0.3 N dead-band: uncompensated nothing arrives; compensated, a
  // third of the cycles deliver 0.3 N.
  for (const double want : {0.1, -0.07, 0.2, 0.29}) {
    DeadbandCompensator c(0.3);
    double sum = 0.0, plain = 0.0;
    const int n = 300;
    for (int i = 0; i < n; ++i) {
      sum += delivered(c.apply({want, 0.0, 0.0, 0.0})[0], 0.3);
      plain += delivered(want, 0.3);
    }
    EXPECT_EQ(plain, 0.0);
    EXPECT_NEAR(sum / n, want, 0.002) << want;
  }
}

TEST(DeadbandCompensator, AFailedDriveIsLeftAsItIsAndResetForgetsTheCarry) {
  DeadbandCompensator c(0.3);
  std::array<bool, kThrusterCount> skip{};
  skip[2] = true;
  const Thrusts out = c.apply({0.1, 0.0, 0.1, 0.0}, skip);
  EXPECT_EQ(out[2], 0.1);  // a failed drive: as it was
  EXPECT_EQ(out[0], 0.0);  // 0.1 < 0.15 rounds to 0, 0.1 carried
  EXPECT_EQ(c.apply({0.1, 0.0, 0.1, 0.0}, skip)[0], 0.3);  // 0.1 + 0.1 carried rounds to 0.3
  EXPECT_EQ(c.apply({0.1, 0.0, 0.0, 0.0})[0], 0.0);        // 0.1 - 0.1 carried
  EXPECT_EQ(c.apply({0.1, 0.0, 0.0, 0.0})[0], 0.0);        // 0.1 carried again
  c.reset();
  EXPECT_EQ(c.apply({0.1, 0.0, 0.0, 0.0})[0], 0.0);  // without the reset: 0.1 + 0.1 -> 0.3
}

}  // namespace
}  // namespace berth::mppi
