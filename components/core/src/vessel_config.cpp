#include "berth/core/vessel_config.hpp"

#include "berth/core/parameters.hpp"

namespace berth {

VesselModelConfig vesselModelConfigFromParameters(params::Parameters& p, const std::string& prefix,
                                                  const VesselModelConfig& defaults) {
  VesselModelConfig c = defaults;
  VesselParams& v = c.vessel;
  v.m11 = p.declareDouble(prefix + "vessel.m11", v.m11, 1e-3, 1e6, "surge mass incl. added mass (kg)");
  v.m22 = p.declareDouble(prefix + "vessel.m22", v.m22, 1e-3, 1e6, "sway mass incl. added mass (kg)");
  v.m33 = p.declareDouble(prefix + "vessel.m33", v.m33, 1e-3, 1e6, "yaw inertia incl. added inertia (kg m^2)");
  v.d11 = p.declareDouble(prefix + "vessel.d11", v.d11, 0.0, 1e6, "linear surge damping (N s/m)");
  v.d22 = p.declareDouble(prefix + "vessel.d22", v.d22, 0.0, 1e6, "linear sway damping (N s/m)");
  v.d33 = p.declareDouble(prefix + "vessel.d33", v.d33, 0.0, 1e6, "linear yaw damping (N m s)");
  v.d11q = p.declareDouble(prefix + "vessel.d11q", v.d11q, 0.0, 1e6, "quadratic surge damping (N s^2/m^2)");
  v.d22q = p.declareDouble(prefix + "vessel.d22q", v.d22q, 0.0, 1e6, "quadratic sway damping (N s^2/m^2)");
  v.d33q = p.declareDouble(prefix + "vessel.d33q", v.d33q, 0.0, 1e6, "quadratic yaw damping (N m s^2)");
  c.footprint.length = p.declareDouble(prefix + "vessel.length", c.footprint.length, 0.01, 100.0, "hull length (m)");
  c.footprint.beam = p.declareDouble(prefix + "vessel.beam", c.footprint.beam, 0.01, 100.0, "hull beam (m)");

  c.thrusters = thrusterLayoutFromParameters(p, prefix, c.thrusters);
  return c;
}

ThrusterLayout thrusterLayoutFromParameters(params::Parameters& p, const std::string& prefix,
                                            const ThrusterLayout& defaults) {
  ThrusterLayout l = defaults;
  for (int i = 0; i < kThrusterCount; ++i) {
    ThrusterSpec& t = l.thrusters[static_cast<std::size_t>(i)];
    const std::string k = prefix + "thrusters.t" + std::to_string(i) + ".";
    t.x = p.declareDouble(k + "x", t.x, -100.0, 100.0, t.name + ": position along base_link x (m)");
    t.y = p.declareDouble(k + "y", t.y, -100.0, 100.0, t.name + ": position along base_link y (m)");
    t.angle = p.declareDouble(k + "angle", t.angle, -7.0, 7.0, t.name + ": direction of positive thrust (rad)");
    t.f_min = p.declareDouble(k + "f_min", t.f_min, -1e4, 0.0, t.name + ": minimum thrust (N)");
    t.f_max = p.declareDouble(k + "f_max", t.f_max, 0.0, 1e4, t.name + ": maximum thrust (N)");
    t.time_constant =
        p.declareDouble(k + "time_constant", t.time_constant, 0.0, 10.0, t.name + ": first-order lag (s), 0 = none");
    t.rate_limit =
        p.declareDouble(k + "rate_limit", t.rate_limit, 0.0, 1e6, t.name + ": max |df/dt| (N/s), 0 = unlimited");
  }
  return l;
}

}  // namespace berth
