// The one vessel model and thrusters (ground floor) as the simulator integrates them: analytic steady states
// and decays, energy conservation of C(nu), the paper's allocation matrix, lag and rate limit.
#include "berth/core/geometry.hpp"
#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace berth;

namespace {
VesselState integrate(const VesselParams& p, VesselState s, BodyForce f, double duration, double dt = 0.01) {
  const auto n = std::llround(duration / dt);
  for (long long i = 0; i < n; ++i) vesselStepRk4(p, s, f, dt);
  return s;
}
}  // namespace

TEST(VesselModel, SteadySurgeSpeedIsThrustOverDamping) {
  const VesselParams p;
  const VesselState s = integrate(p, {0, 0, 0, 0, 0, 0}, {12.0, 0.0, 0.0}, 30.0);
  EXPECT_NEAR(s.u, 12.0 / p.d11, 1e-6);
  EXPECT_NEAR(s.u, 2.0, 1e-6);
  EXPECT_NEAR(s.v, 0.0, 1e-12);
  EXPECT_NEAR(s.r, 0.0, 1e-12);
}

TEST(VesselModel, FreeDecayMatchesExponential) {
  const VesselParams p;
  const double t = 3.0;
  // Surge only, sway only, yaw only: C(nu) nu vanishes with one non-zero velocity.
  const VesselState su = integrate(p, {0, 0, 0, 1.0, 0, 0}, {0, 0, 0}, t);
  EXPECT_NEAR(su.u, std::exp(-p.d11 / p.m11 * t), 1e-9);
  EXPECT_NEAR(su.x, p.m11 / p.d11 * (1 - std::exp(-p.d11 / p.m11 * t)), 1e-9);
  const VesselState sv = integrate(p, {0, 0, 0, 0, 0.5, 0}, {0, 0, 0}, t);
  EXPECT_NEAR(sv.v, 0.5 * std::exp(-p.d22 / p.m22 * t), 1e-9);
  const VesselState sr = integrate(p, {0, 0, 0, 0, 0, 0.8}, {0, 0, 0}, t);
  EXPECT_NEAR(sr.r, 0.8 * std::exp(-p.d33 / p.m33 * t), 1e-9);
  EXPECT_NEAR(sr.psi, 0.8 * p.m33 / p.d33 * (1 - std::exp(-p.d33 / p.m33 * t)), 1e-9);
}

TEST(VesselModel, CoriolisDoesNoWork) {
  VesselParams p;
  p.d11 = p.d22 = p.d33 = 0.0;
  const VesselState s0{0, 0, 0, 0.4, -0.3, 0.5};
  const VesselState s = integrate(p, s0, {0, 0, 0}, 60.0, 0.001);
  const double e0 = kineticEnergy(p, s0);
  EXPECT_NEAR(kineticEnergy(p, s) / e0, 1.0, 1e-6);
  // The motion really coupled the axes (otherwise the test would be trivial).
  EXPECT_GT(std::abs(s.u - s0.u), 1e-2);
}

TEST(Thrusters, AllocationMatrixIsThePapers) {
  const auto b = ThrusterLayout::paperDefault().allocationMatrix();
  const double a = 0.45, bb = 0.90;
  Eigen::Matrix<double, 3, 4> expected;
  expected << 1, 1, 0, 0, 0, 0, 1, 1, a / 2, -a / 2, bb / 2, -bb / 2;
  EXPECT_TRUE(b.isApprox(expected, 1e-12)) << b;
  const BodyForce f = ThrusterLayout::paperDefault().toBodyForce({1.0, 2.0, 3.0, -1.0});
  EXPECT_NEAR(f.X, 3.0, 1e-12);
  EXPECT_NEAR(f.Y, 2.0, 1e-12);
  EXPECT_NEAR(f.N, a / 2 * 1 - a / 2 * 2 + bb / 2 * 3 + bb / 2, 1e-12);
}

TEST(Thrusters, SaturationAndNonFinite) {
  const auto l = ThrusterLayout::paperDefault();
  const Thrusts s = l.saturate({10.0, -10.0, NAN, 3.0});
  EXPECT_EQ(s[0], 6.0);
  EXPECT_EQ(s[1], -6.0);
  EXPECT_EQ(s[2], 0.0);
  EXPECT_EQ(s[3], 3.0);
}

TEST(Thrusters, LagFollowsExponential) {
  auto l = ThrusterLayout::paperDefault();
  for (auto& t : l.thrusters) t.time_constant = 0.2;
  Thrusts a{};
  for (int i = 0; i < 20; ++i) l.updateActual(a, {4.0, -4.0, 0.0, 2.0}, 0.01);
  const double k = 1.0 - std::exp(-0.2 / 0.2);
  EXPECT_NEAR(a[0], 4.0 * k, 1e-12);
  EXPECT_NEAR(a[1], -4.0 * k, 1e-12);
  EXPECT_NEAR(a[3], 2.0 * k, 1e-12);
}

TEST(Thrusters, RateLimitBoundsTheChange) {
  auto l = ThrusterLayout::paperDefault();
  for (auto& t : l.thrusters) t.rate_limit = 10.0;  // N/s
  Thrusts a{};
  l.updateActual(a, {6.0, -6.0, 0.05, 0.0}, 0.1);
  EXPECT_NEAR(a[0], 1.0, 1e-12);
  EXPECT_NEAR(a[1], -1.0, 1e-12);
  EXPECT_NEAR(a[2], 0.05, 1e-12);  // a small step passes unchanged
  for (int i = 0; i < 10; ++i) l.updateActual(a, {6.0, -6.0, 0.05, 0.0}, 0.1);
  EXPECT_NEAR(a[0], 6.0, 1e-12);  // reached, and never beyond the saturation
}

TEST(Thrusters, NoLagMeansImmediate) {
  const auto l = ThrusterLayout::paperDefault();
  Thrusts a{};
  l.updateActual(a, {1.5, 2.5, -3.5, 9.0}, 0.01);
  EXPECT_EQ(a[0], 1.5);
  EXPECT_EQ(a[3], 6.0);
}

TEST(Geometry, PoseIsFiniteOnlyWhenEveryComponentIs) {
  using berth::Pose2;
  EXPECT_TRUE((Pose2{1.0, -2.0, 3.0}.finite()));
  for (int i = 0; i < 3; ++i) {
    for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
      Pose2 p{1.0, -2.0, 3.0};
      (i == 0 ? p.x : i == 1 ? p.y : p.psi) = bad;
      EXPECT_FALSE(p.finite()) << "component " << i << " = " << bad;
    }
  }
}
