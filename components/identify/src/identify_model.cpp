// The model as the identification integrates it (identify_model.hpp) and its public uses:
// laggedThrust and predictFreeRun (identify.hpp; the latter with measured thrust too).
// Compiled for the baseline, as identify.cpp is.
#include "identify_model.hpp"

#include <cstdio>

namespace berth::identify {
namespace detail {

std::vector<CommandSample> saturatedCommands(const std::vector<CommandSample>& in, const ThrusterLayout& layout,
                                             double before) {
  std::vector<CommandSample> out;
  out.reserve(in.size() + 1);
  out.push_back({std::min(before, in.empty() ? before : in.front().t) - 1.0, Thrusts{}});
  for (const auto& c : in) out.push_back({c.t, layout.saturate(c.thrust)});
  return out;
}

std::vector<CommandSample> inputThrusts(const Recording& rec, const ThrusterLayout& layout, double before) {
  if (!rec.measured_thrust || rec.commands.empty()) return saturatedCommands(rec.commands, layout, before);
  return rec.commands;
}

VesselParams vesselFrom(const double* th) {
  VesselParams v;
  v.m11 = th[0];
  v.m22 = th[1];
  v.m33 = th[2];
  v.d11 = th[3];
  v.d22 = th[4];
  v.d33 = th[5];
  v.d11q = th[6];
  v.d22q = th[7];
  v.d33q = th[8];
  return v;
}

std::string fmtd(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

}  // namespace detail

using namespace detail;

std::vector<Thrusts> laggedThrust(const std::vector<CommandSample>& commands, const ThrusterLayout& thrusters,
                                  double tau, const std::vector<double>& t) {
  const auto cmds = saturatedCommands(commands, thrusters, t.empty() ? 0.0 : t.front());
  LagTrack<double> lag(cmds, cmds.front().t, std::max(tau, 1e-6));
  std::vector<Thrusts> out;
  out.reserve(t.size());
  for (double x : t) {
    const auto& f = lag.at(x);
    out.push_back({f[0], f[1], f[2], f[3]});
  }
  return out;
}

std::vector<VelocitySample> predictFreeRun(const Recording& rec, const ThrusterLayout& thrusters,
                                           const VesselParams& vessel, double tau, std::size_t first,
                                           std::size_t last) {
  const auto cmds = inputThrusts(rec, thrusters, rec.odom.front().t - kHistoryS);
  const Allocation B(thrusters);
  const ModelParams<double> p{vessel.m11, vessel.m22, vessel.m33,  vessel.d11, vessel.d22,
                              vessel.d33, vessel.d11q, vessel.d22q, vessel.d33q};
  LagTrack<double> lag(cmds, cmds.front().t, std::max(tau, 1e-6), rec.measured_thrust, driveCommands(rec));
  std::vector<VelocitySample> out;
  const auto& o = rec.odom;
  double nu[3] = {o[first].u, o[first].v, o[first].r};
  lag.at(o[first].t);
  for (std::size_t i = first; i <= last && i < o.size(); ++i) {
    if (i > first) stepVelocity(p, nu, lag, B, o[i - 1].t, o[i].t - o[i - 1].t);
    out.push_back({o[i].t, nu[0], nu[1], nu[2]});
  }
  return out;
}

}  // namespace berth::identify
