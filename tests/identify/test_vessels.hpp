// The user-chosen vessel (not the default), a thruster layout with a given lag and the check of
// identified values against the truth, shared by the identification tests (test_identify.cpp,
// test_identify_measured.cpp).
#pragma once

#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"
#include "berth/identify/identify.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>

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

inline double relErr(double got, double want) { return std::abs(got - want) / std::abs(want); }

/// The first `n` identified values (in kParameterNames order) each within `tol` (relative) of truth[i].
inline void expectParametersWithin(const identify::IdentifyResult& r, const double* truth, int n, double tol) {
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    EXPECT_LT(relErr(r.value[k], truth[i]), tol)
        << identify::kParameterNames[k] << " = " << r.value[k] << ", truth " << truth[i];
  }
}

}  // namespace berth::identify_test
