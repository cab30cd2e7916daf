// The user-chosen vessel (not the default) and a thruster layout with a given lag, shared by
// the identification tests (test_identify.cpp, test_identify_measured.cpp).
#pragma once

#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"

namespace berth::identify_test {

inline VesselParams userVessel() {
  VesselParams v;
  v.m11 = 16.0;
  v.m22 = 30.0;
  v.m33 = 2.1;
  v.d11 = 7.5;
  v.d22 = 11.0;
  v.d33 = 1.8;
  v.d11q = 3.0;
  v.d22q = 6.0;
  v.d33q = 0.4;
  return v;
}

inline ThrusterLayout layoutWithLag(double tau) {
  ThrusterLayout l = ThrusterLayout::vesselDefault();
  for (auto& t : l.thrusters) t.time_constant = tau;
  return l;
}

}  // namespace berth::identify_test
