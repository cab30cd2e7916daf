// The disturbance observer recovers a constant external force from the states the one vessel
// model produces under it, and the optimizer's rollouts then account for it.
#include "berth/mppi/tools/disturbance_observer.hpp"
#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace berth;

namespace {
// Integrates the plant for one 0.1 s control period at 0.01 s with a world-frame force.
void plantPeriod(const VesselParams& p, VesselState& s, const BodyForce& thrust, double fx, double fy,
                 double n) {
  for (int i = 0; i < 10; ++i) {
    const double c = std::cos(s.psi), sn = std::sin(s.psi);
    vesselStepRk4(p, s, BodyForce{thrust.X + c * fx + sn * fy, thrust.Y + c * fy - sn * fx, thrust.N + n},
                       0.01);
  }
}
}  // namespace

TEST(DisturbanceObserver, ConvergesToAConstantWorldForce) {
  const VesselParams p;
  const auto layout = ThrusterLayout::paperDefault();
  mppi::DisturbanceObserver obs({true, 1.0, 5.0, 2.0, 10}, p, layout);
  VesselState s{0, 0, 0.7, 0, 0, 0};
  const Thrusts f{1.0, 0.5, 0.2, -0.2};
  const double fx = 0.8, fy = -0.6, n = 0.1;
  for (int k = 0; k < 150; ++k) {  // 15 s
    obs.update(s, f, f, 0.1);
    plantPeriod(p, s, layout.toBodyForce(f), fx, fy, n);
  }
  EXPECT_NEAR(obs.fx(), fx, 0.03);
  EXPECT_NEAR(obs.fy(), fy, 0.03);
  EXPECT_NEAR(obs.n(), n, 0.01);
}

TEST(DisturbanceObserver, StaysAtZeroWithoutDisturbanceAndClamps) {
  const VesselParams p;
  const auto layout = ThrusterLayout::paperDefault();
  mppi::DisturbanceObserver obs({true, 1.0, 0.5, 2.0, 10}, p, layout);
  VesselState s{0, 0, 0.0, 0, 0, 0};
  const Thrusts f{2.0, 2.0, 1.0, -1.0};
  for (int k = 0; k < 50; ++k) {
    obs.update(s, f, f, 0.1);
    plantPeriod(p, s, layout.toBodyForce(f), 0.0, 0.0, 0.0);
  }
  EXPECT_NEAR(obs.fx(), 0.0, 1e-6);
  EXPECT_NEAR(obs.fy(), 0.0, 1e-6);
  // A 3 N push is clamped to the 0.5 N limit.
  for (int k = 0; k < 100; ++k) {
    obs.update(s, f, f, 0.1);
    plantPeriod(p, s, layout.toBodyForce(f), 3.0, 0.0, 0.0);
  }
  EXPECT_NEAR(std::hypot(obs.fx(), obs.fy()), 0.5, 1e-9);
  obs.reset();
  EXPECT_EQ(obs.fx(), 0.0);
}

TEST(DisturbanceObserver, DisabledDoesNothing) {
  const VesselParams p;
  mppi::DisturbanceObserver obs({false, 1.0, 5.0, 2.0, 10}, p, ThrusterLayout::paperDefault());
  VesselState s{0, 0, 0, 0, 0, 0};
  for (int k = 0; k < 20; ++k) {
    obs.update(s, {}, {}, 0.1);
    plantPeriod(p, s, {0, 0, 0}, 2.0, 0.0, 0.0);
  }
  EXPECT_EQ(obs.fx(), 0.0);
}
