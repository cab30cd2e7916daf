#include "berth/sim/disturbance.hpp"

#include "berth/core/parameters.hpp"

#include <cmath>
#include <numbers>

namespace berth::sim {
namespace {

// World-frame force (fx, fy) in the body frame of heading psi.
inline void toBody(double fx, double fy, double psi, double& x, double& y) {
  const double c = std::cos(psi), s = std::sin(psi);
  x = c * fx + s * fy;
  y = -s * fx + c * fy;
}

// The damping force d(nu) nu of one axis (linear + quadratic).
inline double damping(double lin, double quad, double v) { return lin * v + quad * std::abs(v) * v; }

}  // namespace

const char* toString(DisturbanceSpec::Kind k) {
  switch (k) {
    case DisturbanceSpec::Kind::none: return "none";
    case DisturbanceSpec::Kind::current: return "current";
    case DisturbanceSpec::Kind::wind: return "wind";
    case DisturbanceSpec::Kind::waves: return "waves";
    case DisturbanceSpec::Kind::current_wind: return "current_wind";
  }
  return "?";
}

BodyForce CurrentDisturbance::force(double, const VesselState& s) {
  double uc = 0.0, vc = 0.0;
  toBody(spec_.speed * std::cos(spec_.direction), spec_.speed * std::sin(spec_.direction), s.psi, uc, vc);
  const double ur = s.u - uc, vr = s.v - vc;
  // The model subtracts d(nu) nu; the water resists the relative velocity instead.
  return {damping(vessel_.d11, vessel_.d11q, s.u) - damping(vessel_.d11, vessel_.d11q, ur),
          damping(vessel_.d22, vessel_.d22q, s.v) - damping(vessel_.d22, vessel_.d22q, vr), 0.0};
}

void WindDisturbance::reset(std::uint64_t seed) {
  rng_.reseed(seed, rng_stream::kDisturbance);
  // Start in the stationary distribution so there is no warm-up transient.
  gust_x_ = spec_.gust_sigma * rng_.normal();
  gust_y_ = spec_.gust_sigma * rng_.normal();
  last_t_ = 0.0;
}

BodyForce WindDisturbance::force(double t, const VesselState& s) {
  const double dt = t - last_t_;
  if (dt > 0.0 && spec_.gust_sigma > 0.0) {
    // Exact discretisation of dx = -x/T dt + sigma sqrt(2/T) dW.
    const double a = std::exp(-dt / spec_.gust_time_constant);
    const double b = spec_.gust_sigma * std::sqrt(1.0 - a * a);
    gust_x_ = a * gust_x_ + b * rng_.normal();
    gust_y_ = a * gust_y_ + b * rng_.normal();
  }
  last_t_ = std::max(last_t_, t);
  const double fx = spec_.mean_force * std::cos(spec_.direction) + gust_x_;
  const double fy = spec_.mean_force * std::sin(spec_.direction) + gust_y_;
  BodyForce f{0.0, 0.0, 0.0};
  toBody(fx, fy, s.psi, f.X, f.Y);
  f.N = spec_.yaw_moment_arm * f.Y;
  return f;
}

void WaveDisturbance::reset(std::uint64_t seed) {
  Rng rng(seed, rng_stream::kDisturbance + 100);
  const int n = std::max(spec_.components, 0);
  omega_.assign(static_cast<std::size_t>(n), 0.0);
  phase_.assign(static_cast<std::size_t>(n), 0.0);
  yaw_phase_.assign(static_cast<std::size_t>(n), 0.0);
  for (int k = 0; k < n; ++k) {
    const double spread = n > 1 ? 0.8 + 0.4 * k / (n - 1) : 1.0;
    omega_[static_cast<std::size_t>(k)] = 2.0 * std::numbers::pi / (spec_.period * spread);
    phase_[static_cast<std::size_t>(k)] = rng.uniform(0.0, 2.0 * std::numbers::pi);
    yaw_phase_[static_cast<std::size_t>(k)] = rng.uniform(0.0, 2.0 * std::numbers::pi);
  }
}

BodyForce WaveDisturbance::force(double t, const VesselState& s) {
  double along = 0.0, yaw = 0.0;
  for (std::size_t k = 0; k < omega_.size(); ++k) {
    along += spec_.amplitude * std::sin(omega_[k] * t + phase_[k]);
    yaw += spec_.yaw_amplitude * std::sin(omega_[k] * t + yaw_phase_[k]);
  }
  BodyForce f{0.0, 0.0, yaw};
  toBody(along * std::cos(spec_.direction), along * std::sin(spec_.direction), s.psi, f.X, f.Y);
  return f;
}

void CompositeDisturbance::reset(std::uint64_t seed) {
  std::uint64_t sm = seed;
  for (auto& p : parts_) p->reset(Rng::splitmix64(sm));
}

BodyForce CompositeDisturbance::force(double t, const VesselState& s) {
  BodyForce sum{0.0, 0.0, 0.0};
  for (auto& p : parts_) {
    const BodyForce f = p->force(t, s);
    sum.X += f.X;
    sum.Y += f.Y;
    sum.N += f.N;
  }
  return sum;
}

std::unique_ptr<Disturbance> makeDisturbance(const DisturbanceSpec& spec, const VesselParams& vessel) {
  using K = DisturbanceSpec::Kind;
  switch (spec.kind) {
    case K::none: return std::make_unique<NoDisturbance>();
    case K::current: return std::make_unique<CurrentDisturbance>(spec.current, vessel);
    case K::wind: return std::make_unique<WindDisturbance>(spec.wind);
    case K::waves: return std::make_unique<WaveDisturbance>(spec.waves);
    case K::current_wind: {
      auto c = std::make_unique<CompositeDisturbance>();
      c->add(std::make_unique<CurrentDisturbance>(spec.current, vessel));
      c->add(std::make_unique<WindDisturbance>(spec.wind));
      return c;
    }
  }
  return std::make_unique<NoDisturbance>();
}

DisturbanceSpec disturbanceSpecFromParameters(params::Parameters& p) {
  DisturbanceSpec s;
  const std::string kind = p.declareString("disturbance.preset", "none",
                                           {"none", "current", "wind", "waves", "current_wind"},
                                           "environmental disturbance preset");
  for (auto k : {DisturbanceSpec::Kind::none, DisturbanceSpec::Kind::current, DisturbanceSpec::Kind::wind,
                 DisturbanceSpec::Kind::waves, DisturbanceSpec::Kind::current_wind}) {
    if (kind == toString(k)) s.kind = k;
  }
  constexpr double kPi = std::numbers::pi;
  s.current.speed = p.declareDouble("disturbance.current.speed", s.current.speed, 0.0, 5.0, "current speed (m/s)");
  s.current.direction = p.declareDouble("disturbance.current.direction", s.current.direction, -2 * kPi, 2 * kPi,
                                        "world direction the water flows towards (rad)");
  s.wind.mean_force = p.declareDouble("disturbance.wind.mean_force", s.wind.mean_force, 0.0, 100.0,
                                      "steady wind force (N)");
  s.wind.direction = p.declareDouble("disturbance.wind.direction", s.wind.direction, -2 * kPi, 2 * kPi,
                                     "world direction the wind pushes towards (rad)");
  s.wind.gust_sigma =
      p.declareDouble("disturbance.wind.gust_sigma", s.wind.gust_sigma, 0.0, 100.0, "gust std per world axis (N)");
  s.wind.gust_time_constant = p.declareDouble("disturbance.wind.gust_time_constant", s.wind.gust_time_constant, 0.01,
                                              1000.0, "gust correlation time (s)");
  s.wind.yaw_moment_arm = p.declareDouble("disturbance.wind.yaw_moment_arm", s.wind.yaw_moment_arm, -5.0, 5.0,
                                          "centre of pressure ahead of base_link (m)");
  s.waves.amplitude =
      p.declareDouble("disturbance.waves.amplitude", s.waves.amplitude, 0.0, 100.0, "force per component (N)");
  s.waves.period = p.declareDouble("disturbance.waves.period", s.waves.period, 0.1, 100.0, "mean wave period (s)");
  s.waves.direction = p.declareDouble("disturbance.waves.direction", s.waves.direction, -2 * kPi, 2 * kPi,
                                      "world direction of wave travel (rad)");
  s.waves.yaw_amplitude = p.declareDouble("disturbance.waves.yaw_amplitude", s.waves.yaw_amplitude, 0.0, 100.0,
                                          "yaw moment per component (N m)");
  s.waves.components = static_cast<int>(
      p.declareInt("disturbance.waves.components", s.waves.components, 1, 32, "number of sinusoids"));
  return s;
}

std::unique_ptr<Disturbance> disturbanceFromParameters(params::Parameters& p, const VesselParams& vessel,
                                                       std::uint64_t seed) {
  auto d = makeDisturbance(disturbanceSpecFromParameters(p), vessel);
  d->reset(seed);
  return d;
}

}  // namespace berth::sim
