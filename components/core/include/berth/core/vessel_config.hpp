// The vessel model's parameter set as read from a parameter file: hydrodynamics, thrusters and
// hull. The simulator reads it at the top level (`vessel.*`, `thrusters.*`); the MPPI controller
// reads its own copy under `model.` — one model, two parameter sets, one declaration.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"

#include <string>

namespace berth::params {
class Parameters;
}

namespace berth {

struct VesselModelConfig {
  VesselParams vessel;
  ThrusterLayout thrusters;
  Footprint footprint;
};

/// Declares `<prefix>vessel.{m11, m22, m33, d11, d22, d33, d11q, d22q, d33q, length, beam}` and
/// `<prefix>thrusters.t<i>.{x, y, angle, f_min, f_max, time_constant, rate_limit}` (i = 0..3)
/// with `defaults` as the defaults. Throws params::ParameterError on a bad value.
VesselModelConfig vesselModelConfigFromParameters(params::Parameters& p, const std::string& prefix,
                                                  const VesselModelConfig& defaults);

/// The thruster part alone, `<prefix>thrusters.t<i>.*` (the tools that need the geometry but
/// not the hull: berth_identify, berth_excite).
ThrusterLayout thrusterLayoutFromParameters(params::Parameters& p, const std::string& prefix,
                                            const ThrusterLayout& defaults = ThrusterLayout::vesselDefault());

}  // namespace berth
