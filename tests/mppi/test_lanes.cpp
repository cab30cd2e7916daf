// The rollouts' lane maths: the fused cosine-and-sine and the inlined RK4 step give bit for bit
// what Eigen's .cos()/.sin() and called (not inlined) derivatives give.
#include "berth/core/vessel_model.hpp"
#include "berth/mppi/models/lanes.hpp"
#include "berth/mppi/tools/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace berth;
using namespace berth::mppi;

namespace {

int laneMismatches(const Lane& a, const Lane& b) {
  int bad = 0;
  for (int l = 0; l < kLanes; ++l) bad += std::memcmp(&a[l], &b[l], sizeof(float)) != 0;
  return bad;
}

// Bit-for-bit comparison of cosSinLanes with Eigen's .cos() and .sin() on one lane.
int countMismatches(const Lane& x) {
  Lane c, s;
  cosSinLanes(x, c, s);
  const Lane ce = x.cos(), se = x.sin();
  return laneMismatches(c, ce) + laneMismatches(s, se);
}

Lane randomLane(std::uint32_t& h, float lo, float hi) {
  Lane x;
  for (int l = 0; l < kLanes; ++l) {
    h = hash32(h + 1);
    x[l] = lo + (hi - lo) * float(h >> 8) * (1.0f / 16777216.0f);
  }
  return x;
}

using Derivative = VesselStateT<Lane> (*)(const VesselParamsF&, const VesselStateT<Lane>&, const BodyForceT<Lane>&,
                                          const Lane&, const Lane&);
// Called through a volatile pointer: never inlined, its results rounded as a call returns them.
Derivative volatile called_derivative = &vesselDerivative<Lane, VesselParamsF>;

/// RK4 as vesselStepRk4 writes it, each stage a call.
void calledRk4(const VesselParamsF& p, VesselStateT<Lane>& s, const BodyForceT<Lane>& f, float dt) {
  auto stage = [&](const VesselStateT<Lane>& x) {
    Lane c, sn;
    cosSinLanes(x.psi, c, sn);
    return called_derivative(p, x, f, c, sn);
  };
  const VesselStateT<Lane> k1 = stage(s);
  const VesselStateT<Lane> k2 = stage(berth::detail::axpy(s, k1, 0.5f * dt));
  const VesselStateT<Lane> k3 = stage(berth::detail::axpy(s, k2, 0.5f * dt));
  const VesselStateT<Lane> k4 = stage(berth::detail::axpy(s, k3, dt));
  const float w = dt / 6.0f;
  s.x = s.x + w * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
  s.y = s.y + w * (k1.y + 2 * k2.y + 2 * k3.y + k4.y);
  s.psi = s.psi + w * (k1.psi + 2 * k2.psi + 2 * k3.psi + k4.psi);
  s.u = s.u + w * (k1.u + 2 * k2.u + 2 * k3.u + k4.u);
  s.v = s.v + w * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
  s.r = s.r + w * (k1.r + 2 * k2.r + 2 * k3.r + k4.r);
}

}  // namespace

TEST(LanesRk4, InlinedStepEqualsCalledDerivativesBitForBit) {
  // As the rollouts step: the force a sum of products of the thrusts, each step started from the
  // cosine and sine of the last one's heading.
  VesselParamsF p;
  p.d11q = 1.5f;  // the quadratic terms too
  p.d22q = 2.0f;
  p.d33q = 0.3f;
  const float b[3][4] = {{1, 1, 0, 0}, {0, 0, 1, 1}, {0.3f, -0.3f, 0.5f, -0.5f}};
  std::uint32_t h = 99;
  int bad = 0;
  for (int i = 0; i < 200; ++i) {
    VesselStateT<Lane> a{randomLane(h, -20, 20), randomLane(h, -20, 20), randomLane(h, -4, 4),
                         randomLane(h, -1, 1.5f),  randomLane(h, -0.6f, 0.6f), randomLane(h, -0.8f, 0.8f)};
    VesselStateT<Lane> ref = a;
    Lane ca, sa;
    cosSinLanes(a.psi, ca, sa);
    for (int step = 0; step < 16; ++step) {
      const Lane t[4] = {randomLane(h, -6, 6), randomLane(h, -6, 6), randomLane(h, -6, 6), randomLane(h, -6, 6)};
      BodyForceT<Lane> f;
      f.X = b[0][0] * t[0] + b[0][1] * t[1] + b[0][2] * t[2] + b[0][3] * t[3];
      f.Y = b[1][0] * t[0] + b[1][1] * t[1] + b[1][2] * t[2] + b[1][3] * t[3];
      f.N = b[2][0] * t[0] + b[2][1] * t[1] + b[2][2] * t[2] + b[2][3] * t[3];
      vesselStepRk4(p, a, f, 0.1f, ca, sa);
      cosSinLanes(a.psi, ca, sa);
      calledRk4(p, ref, f, 0.1f);
    }
    bad += laneMismatches(a.x, ref.x) + laneMismatches(a.y, ref.y) + laneMismatches(a.psi, ref.psi) +
           laneMismatches(a.u, ref.u) + laneMismatches(a.v, ref.v) + laneMismatches(a.r, ref.r);
    ASSERT_TRUE(a.u.isFinite().all());
  }
  EXPECT_EQ(bad, 0) << "of " << 200 * 6 * kLanes << " values after 16 steps";
}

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
