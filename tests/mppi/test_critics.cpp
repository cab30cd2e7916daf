// Each cost term on hand-computed states (default dock: centre (10, -5), walls y = -5 +/- 1.75 and
// x = 12, entry (8, -5)).
#include "closed_loop.hpp"

#include "berth/mppi/critics/clearance.hpp"
#include "berth/mppi/critics/dock_goal.hpp"
#include "berth/mppi/critics/dock_heading.hpp"
#include "berth/mppi/critics/dock_orientation.hpp"
#include "berth/mppi/critics/entrance.hpp"
#include "berth/mppi/critics/terminal.hpp"
#include "berth/mppi/critics/velocity.hpp"
#include "berth/core/rng.hpp"

#include <gtest/gtest.h>

using namespace berth;
using namespace berth::mppi;

namespace {

template <class C>
C make(Profile profile) {
  params::Parameters p("berth_mppi");
  C c;
  c.initialize(p, "critics.test", profile);
  return c;
}

/// The critic's cost for one state (all lanes equal), derived quantities as the optimizer does.
float costOf(const Critic& c, VesselState s, bool latched, bool terminal = false) {
  const DockContext d = makeDockContext(loop::defaultDock(), latched);
  const Lane x = Lane::Constant(float(s.x)), y = Lane::Constant(float(s.y)), psi = Lane::Constant(float(s.psi));
  const Lane u = Lane::Constant(float(s.u)), v = Lane::Constant(float(s.v)), r = Lane::Constant(float(s.r));
  const Lane cp = psi.cos(), sp = psi.sin();
  const Lane dx = x - d.cx, dy = y - d.cy;
  const Lane xd = d.cos_psi * dx + d.sin_psi * dy, yd = -d.sin_psi * dx + d.cos_psi * dy;
  const Lane ce = cp * d.cos_psi + sp * d.sin_psi, se = sp * d.cos_psi - cp * d.sin_psi;
  const Lane dg = (dx.square() + dy.square()).sqrt();
  const Lane de = ((x - d.ex).square() + (y - d.ey).square()).sqrt();
  const CriticData data{x, y, psi, u, v, r, cp, sp, xd, yd, ce, se, dg, de, d, 0.75f, 0.5f, 0, 10, terminal};
  Lane cost = Lane::Zero();
  c.score(data, cost);
  EXPECT_TRUE((cost == cost[0]).all());
  return cost[0];
}

}  // namespace

TEST(DockGoalCritic, PaperIsUnsquaredDistance) {
  const auto c = make<DockGoalCritic>(Profile::kPaper);
  EXPECT_NEAR(costOf(c, {7, -5, 0, 0, 0, 0}, false), 3.0f, 1e-5f);
  EXPECT_NEAR(costOf(c, {13, -1, 0, 0, 0, 0}, false), 5.0f, 1e-5f);
}

TEST(DockGoalCritic, BerthOnlyAfterTheEntryWithHuberAndAxis) {
  const auto c = make<DockGoalCritic>(Profile::kBerth);
  EXPECT_EQ(costOf(c, {7, -5, 0, 0, 0, 0}, false), 0.0f);
  // d = hypot(1, 0.5); 3 (sqrt(d^2 + 0.01) - 0.1) + 10 * 0.25
  const double d2 = 1.25;
  EXPECT_NEAR(costOf(c, {9, -4.5, 0, 0, 0, 0}, true), 3 * (std::sqrt(d2 + 0.01) - 0.1) + 2.5, 1e-4);
}

TEST(VelocityCritic, PaperPenalisesSlowAsWellAsFast) {
  const auto c = make<VelocityCritic>(Profile::kPaper);
  const double sp = std::hypot(-0.2, 0.1);
  EXPECT_NEAR(costOf(c, {0, 0, 0, -0.2, 0.1, 0.5}, false), 0.08 * 0.2 + 0.01 + 10 * 0.25 + 5 * std::pow(sp - 0.3, 2), 1e-5);
  EXPECT_NEAR(costOf(c, {0, 0, 0, 0, 0, 0}, false), 5 * 0.09, 1e-6);  // standing still costs
}

TEST(VelocityCritic, BerthHingeWithFallingLimit) {
  const auto c = make<VelocityCritic>(Profile::kBerth);
  // Far (d > 5): limit 0.4, speed 0.2236 below it -> only back, lateral, rotation.
  EXPECT_NEAR(costOf(c, {0, -5, 0, -0.2, 0.1, 0.5}, false), 0.5 * 0.2 + 0.01 + 5 * 0.25, 1e-5);
  EXPECT_NEAR(costOf(c, {0, -5, 0, 0, 0, 0}, false), 0.0, 1e-7);
  // At the berth (d <= 0.3): limit 0.05; 0.25 m/s ahead -> 200 * 0.2^2.
  EXPECT_NEAR(costOf(c, {10.1, -5, 0, 0.25, 0, 0}, false), 200 * 0.04, 1e-4);
  // Halfway (d = 2.65): limit 0.05 + 0.35 * 0.5 = 0.225.
  EXPECT_NEAR(costOf(c, {7.35, -5, 0, 0.3, 0, 0}, false), 200 * std::pow(0.3 - 0.225, 2), 1e-4);
}

TEST(DockHeadingCritic, PaperAngleToTheBearingBeyondThreshold) {
  const auto c = make<DockHeadingCritic>(Profile::kPaper);
  EXPECT_NEAR(costOf(c, {6, -5, 0.5, 0, 0, 0}, false), 3 * 0.25, 1e-4);
  EXPECT_NEAR(costOf(c, {10, -9, 0.0, 0, 0, 0}, false), 3 * std::pow(M_PI / 2, 2), 1e-3);  // dock is straight north
  EXPECT_EQ(costOf(c, {10.2, -5, 0.5, 0, 0, 0}, false), 0.0f);
}

TEST(DockHeadingCritic, BerthAlignsWithTheDockNearTheEntry) {
  const auto c = make<DockHeadingCritic>(Profile::kBerth);
  EXPECT_NEAR(costOf(c, {7.5, -5, 0.4, 0, 0, 0}, false), 10 * 2 * (1 - std::cos(0.4)), 1e-4);  // within 1 m
  EXPECT_NEAR(costOf(c, {6, -5, 0.4, 0, 0, 0}, false), 0.5 * 10 * 2 * (1 - std::cos(0.4)), 1e-4);  // 2 m: half
  EXPECT_EQ(costOf(c, {2, -5, 0.4, 0, 0, 0}, false), 0.0f);
  EXPECT_EQ(costOf(c, {7.5, -5, 0.4, 0, 0, 0}, true), 0.0f);
}

TEST(DockOrientationCritic, PaperWithinThresholdWrapped) {
  const auto c = make<DockOrientationCritic>(Profile::kPaper);
  EXPECT_NEAR(costOf(c, {10.2, -5, 0.3, 0, 0, 0}, false), 0.09, 1e-5);
  EXPECT_NEAR(costOf(c, {10.2, -5, 2 * M_PI - 0.3, 0, 0, 0}, false), 0.09, 1e-4);
  EXPECT_EQ(costOf(c, {9, -5, 0.3, 0, 0, 0}, false), 0.0f);
}

TEST(DockOrientationCritic, BerthAfterTheEntry) {
  const auto c = make<DockOrientationCritic>(Profile::kBerth);
  EXPECT_NEAR(costOf(c, {9, -5, 0.3, 0, 0, 0}, true), 30 * 2 * (1 - std::cos(0.3)), 1e-4);
  EXPECT_EQ(costOf(c, {9, -5, 0.3, 0, 0, 0}, false), 0.0f);
}

TEST(ClearanceCritic, PaperSteps) {
  const auto c = make<ClearanceCritic>(Profile::kPaper);
  EXPECT_EQ(costOf(c, {10, -5, 0, 0, 0, 0}, false), 0.0f);
  EXPECT_NEAR(costOf(c, {10, -3.9, 0, 0, 0, 0}, false), 2 * 10, 1e-5);  // corners 0.15 m from the wall
  EXPECT_NEAR(costOf(c, {10, -4.2, 0, 0, 0, 0}, false), 2 * 5, 1e-5);   // 0.45 m
  EXPECT_NEAR(costOf(c, {10.9, -5, 0, 0, 0, 0}, false), 2 * 5, 1e-5);   // bow 0.35 m from the back wall
}

TEST(ClearanceCritic, BerthBarrierAndWallTips) {
  const auto c = make<ClearanceCritic>(Profile::kBerth);
  EXPECT_NEAR(costOf(c, {10, -4.2, 0, 0, 0, 0}, false), 0.0f, 1e-6f);  // 0.45 - 0.05 = safe distance
  EXPECT_NEAR(costOf(c, {10, -4.0, 0, 0, 0, 0}, false), 30 * 0.25, 1e-4);  // 0.2 of 0.4 left
  EXPECT_NEAR(costOf(c, {10, -3.8, 0, 0, 0, 0}, false), 30 * 1.0 + 1000, 1e-2);  // 0.05 - 0.05: contact
  // A wall tip 0.05 m ahead of the middle of the bow face: the corners are 0.5 m away.
  EXPECT_GE(costOf(c, {7.2, -3.25, 0, 0, 0, 0}, false), 1000.0f);
  EXPECT_EQ(costOf(make<ClearanceCritic>(Profile::kPaper), {7.2, -3.25, 0, 0, 0, 0}, false), 0.0f);
}

TEST(EntranceCritic, PaperDistanceUntilLatched) {
  const auto c = make<EntranceCritic>(Profile::kPaper);
  EXPECT_NEAR(costOf(c, {5, -5, 0, 0, 0, 0}, false), 9.0f, 1e-5f);
  EXPECT_EQ(costOf(c, {5, -5, 0, 0, 0, 0}, true), 0.0f);
}

TEST(EntranceCritic, BerthPathGoesAroundTheDock) {
  const auto c = make<EntranceCritic>(Profile::kBerth);
  EXPECT_NEAR(costOf(c, {5, -5, 0, 0, 0, 0}, false), 9.0f, 1e-4f);  // on the axis: straight
  // Behind at (15, -5): around the corner (3.2, 2.95) of the inflated box, along it, to G = (-3.6, 0), to E;
  // the way round is measured from the tie-break line 0.1 m right of the axis.
  const double path = std::hypot(1.8, 2.95 - 0.1) + 6.4 + std::hypot(0.4, 2.95) + 1.6;
  EXPECT_NEAR(costOf(c, {15, -5, 0, 0, 0, 0}, false), 3 * path, 1e-3);
  // Symmetric about the tie-break line (y_dock = -0.1), the side north of it shorter.
  EXPECT_NEAR(costOf(c, {15, -9.1, 0, 0, 0, 0}, false), costOf(c, {15, -1.1, 0, 0, 0, 0}, false), 1e-4);
  EXPECT_LT(costOf(c, {15, -4.8, 0, 0, 0, 0}, false), costOf(c, {15, -5.2, 0, 0, 0, 0}, false));
  EXPECT_EQ(costOf(c, {15, -5, 0, 0, 0, 0}, true), 0.0f);
}

TEST(DockPath, IsContinuousAroundTheDock) {
  const DockContext d = makeDockContext(loop::defaultDock(), false);
  const DockPathShape shape;
  // Walk a ring of radius 5 m around the dock centre; neighbouring points must have close costs.
  double prev = -1;
  for (int i = 0; i <= 3600; ++i) {
    const double a = 2 * M_PI * i / 3600.0;
    const float c = dockPathDistance(d, shape, Lane::Constant(float(5 * std::cos(a))), Lane::Constant(float(5 * std::sin(a))))[0];
    if (prev >= 0) {
      EXPECT_LT(std::abs(c - prev), 0.05) << "angle " << a;
    }
    prev = c;
  }
}

TEST(TerminalCritic, BerthStopsAtTheBerth) {
  const auto c = make<TerminalCritic>(Profile::kBerth);
  EXPECT_EQ(costOf(c, {10.1, -5, 0.1, 0.1, 0, 0}, true, false), 0.0f);  // not the last step
  EXPECT_NEAR(costOf(c, {10.1, -5, 0.1, 0.1, 0, 0.1}, true, true),
              200 * 0.01 + 200 * 2 * (1 - std::cos(0.1)) + 500 * 0.01 + 200 * 0.01, 1e-3);
  EXPECT_FALSE(make<TerminalCritic>(Profile::kPaper).enabled());
}

// hullDistance(d, beyond) leaves out the walls that are farther than `beyond` from the hull in
// every lane of a packet (the clearance cost's cull): wherever the full distance is within
// `beyond` it is the same to the bit, elsewhere it stays beyond `beyond`; so the cost is the same.
TEST(ClearanceCritic, LeavingOutFarWallsChangesNoDistanceThatCosts) {
  const auto c = make<ClearanceCritic>(Profile::kBerth);
  const DockContext d = makeDockContext(loop::defaultDock(), false);
  Rng rng(5);
  int near_lanes = 0, packets_culled = 0;
  for (int k = 0; k < 400; ++k) {
    // Packets spread over 1-8 m around a point near the dock (centre (10, -5), 3.5 m wide).
    const double cx = rng.uniform(5.0, 15.0), cy = rng.uniform(-10.0, 0.0), spread = rng.uniform(0.05, 1.0);
    Lane x, y, psi;
    for (int l = 0; l < kLanes; ++l) {
      x[l] = float(cx + spread * rng.uniform(-1.0, 1.0));
      y[l] = float(cy + spread * rng.uniform(-1.0, 1.0));
      psi[l] = float(rng.uniform(-3.1, 3.1));
    }
    const Lane z = Lane::Zero(), cp = psi.cos(), sp = psi.sin();
    const CriticData data{x, y, psi, z, z, z, cp, sp, z, z, z, z, z, z, d, 0.75f, 0.5f, 0, 10, false};
    const float beyond = 0.46f;
    const Lane all = c.hullDistance(data), culled = c.hullDistance(data, beyond);
    packets_culled += (culled != all).any();
    for (int l = 0; l < kLanes; ++l) {
      if (all[l] < beyond) {
        ++near_lanes;
        EXPECT_EQ(culled[l], all[l]) << "packet " << k << " lane " << l;
      } else {
        EXPECT_GE(culled[l], beyond) << "packet " << k << " lane " << l;
      }
    }
  }
  EXPECT_GT(near_lanes, 200);     // the test saw hulls near the walls
  EXPECT_GT(packets_culled, 20);  // ... and packets where a far wall was left out
}
