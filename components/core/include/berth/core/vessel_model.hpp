// The one 3-DOF vessel model of Berth (Fossen): M nu_dot + C(nu) nu + D(nu) nu = tau + tau_d,
// eta_dot = R(psi) nu. The simulator integrates it in double at a fine step; the MPPI rollouts
// integrate the very same template on SIMD packets of float (one lane per sample) — two
// parameter sets, one piece of code.
//
// The scalar type S is either a floating-point number or an Eigen array (coefficient-wise
// maths, found by ADL: sin, cos, abs). All functions are allocation-free.
#pragma once

#include <cmath>
#include <type_traits>

// Forced inlining where a function attribute allows it (the rollouts' RK4 stages: detail::stage).
#if defined(__GNUC__)
#define BERTH_MODEL_INLINE __attribute__((always_inline)) inline
#else
#define BERTH_MODEL_INLINE inline
#endif

namespace berth {

/// The cosine c and sine sn of x, as cos(x) and sin(x) give them. A SIMD type may specialise
/// this to share the work of the two, bit for bit the same (the MPPI's lanes do:
/// berth/mppi/models/lanes.hpp).
template <class S>
inline void cosSin(const S& x, S& c, S& sn) {
  using std::cos;
  using std::sin;
  c = S(cos(x));
  sn = S(sin(x));
}

/// Physical parameters. M is diagonal with added mass lumped in; damping is linear plus an
/// optional quadratic |nu| nu term. Defaults: the paper code's quarter-scale Roboat.
struct VesselParams {
  double m11 = 12.0, m22 = 24.0, m33 = 1.5;      ///< kg, kg, kg m^2
  double d11 = 6.0, d22 = 8.0, d33 = 1.35;       ///< linear damping, N s/m, N s/m, N m s
  double d11q = 0.0, d22q = 0.0, d33q = 0.0;     ///< quadratic damping, N s^2/m^2 ...
};

/// Pose in the world (x, y, psi) and body velocities (u, v, r).
template <class S>
struct VesselStateT {
  S x, y, psi, u, v, r;
};
using VesselState = VesselStateT<double>;

/// Generalised force in the body frame: surge X (N), sway Y (N), yaw moment N (N m).
template <class S>
struct BodyForceT {
  S X, Y, N;
};
using BodyForce = BodyForceT<double>;

/// Makes x opaque to the optimiser, its value unchanged. A no-op for plain floating point; the
/// MPPI's lanes specialise it (berth/mppi/models/lanes.hpp).
template <class S>
inline void keepRounding(S& /*x*/) {}

namespace detail {
/// The derivative below, forced inline: the rollouts (SIMD lanes) inline it into the RK4 step so
/// that a packet's state stays in registers (berth_bench_mppi 2048x64: 1.70 -> 1.49 ms). Its
/// outputs pass keepRounding: inlined into the RK4 sums, their last multiplications could
/// otherwise be fused into the sums' additions (floating-point contraction), and the results
/// would depend on the compiler's inlining; with it they are bit for bit those of the call.
template <class S, class P>
BERTH_MODEL_INLINE VesselStateT<S> derivative(const P& p, const VesselStateT<S>& s, const BodyForceT<S>& f, const S& c,
                                              const S& sn) {
  using std::abs;
  VesselStateT<S> d;
  d.x = s.u * c - s.v * sn;
  d.y = s.u * sn + s.v * c;
  d.psi = s.r;
  // C(nu) nu = [-m22 v r, m11 u r, (m22 - m11) u v] for the diagonal rigid-body-plus-added mass.
  d.u = (f.X + p.m22 * s.v * s.r - p.d11 * s.u - p.d11q * abs(s.u) * s.u) * (1.0 / p.m11);
  d.v = (f.Y - p.m11 * s.u * s.r - p.d22 * s.v - p.d22q * abs(s.v) * s.v) * (1.0 / p.m22);
  d.r = (f.N - (p.m22 - p.m11) * s.u * s.v - p.d33 * s.r - p.d33q * abs(s.r) * s.r) * (1.0 / p.m33);
  keepRounding(d.x);
  keepRounding(d.y);
  keepRounding(d.u);
  keepRounding(d.v);
  keepRounding(d.r);
  return d;
}
}  // namespace detail

/// Time derivative of the state for a body force (thrust plus disturbance), with the cosine c
/// and sine sn of the heading s.psi given.
template <class S, class P>
inline VesselStateT<S> vesselDerivative(const P& p, const VesselStateT<S>& s, const BodyForceT<S>& f, const S& c,
                                        const S& sn) {
  return detail::derivative(p, s, f, c, sn);
}

/// Time derivative of the state for a body force (thrust plus disturbance).
template <class S, class P>
inline VesselStateT<S> vesselDerivative(const P& p, const VesselStateT<S>& s, const BodyForceT<S>& f) {
  S c, sn;
  cosSin(s.psi, c, sn);
  return vesselDerivative(p, s, f, c, sn);
}

namespace detail {
/// An RK4 stage: plain floating point (the simulator, the estimators) calls the derivative as it
/// always has, and the compiler decides; SIMD lanes inline it.
template <class S, class P>
BERTH_MODEL_INLINE VesselStateT<S> stage(const P& p, const VesselStateT<S>& s, const BodyForceT<S>& f, const S& c,
                                         const S& sn) {
  if constexpr (std::is_floating_point_v<S>) {
    return vesselDerivative(p, s, f, c, sn);
  } else {
    return derivative(p, s, f, c, sn);
  }
}
template <class S, class P>
BERTH_MODEL_INLINE VesselStateT<S> stage(const P& p, const VesselStateT<S>& s, const BodyForceT<S>& f) {
  if constexpr (std::is_floating_point_v<S>) {
    return vesselDerivative(p, s, f);
  } else {
    S c, sn;
    cosSin(s.psi, c, sn);
    return derivative(p, s, f, c, sn);
  }
}
}  // namespace detail

namespace detail {
template <class S, class T>
inline VesselStateT<S> axpy(const VesselStateT<S>& s, const VesselStateT<S>& d, T h) {
  return {s.x + h * d.x, s.y + h * d.y, s.psi + h * d.psi, s.u + h * d.u, s.v + h * d.v, s.r + h * d.r};
}
}  // namespace detail

/// One classical Runge-Kutta 4 step of length dt with the force held constant over the step,
/// the cosine and sine of the initial heading given (a caller that has them, the MPPI rollouts,
/// saves the first stage's). The heading is not wrapped (callers wrap where they compare angles).
template <class S, class P, class T>
inline void vesselStepRk4(const P& p, VesselStateT<S>& s, const BodyForceT<S>& f, T dt, const S& cos_psi,
                          const S& sin_psi) {
  const VesselStateT<S> k1 = detail::stage(p, s, f, cos_psi, sin_psi);
  const VesselStateT<S> k2 = detail::stage(p, detail::axpy(s, k1, T(0.5) * dt), f);
  const VesselStateT<S> k3 = detail::stage(p, detail::axpy(s, k2, T(0.5) * dt), f);
  const VesselStateT<S> k4 = detail::stage(p, detail::axpy(s, k3, dt), f);
  const T w = dt / T(6);
  s.x = s.x + w * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
  s.y = s.y + w * (k1.y + 2 * k2.y + 2 * k3.y + k4.y);
  s.psi = s.psi + w * (k1.psi + 2 * k2.psi + 2 * k3.psi + k4.psi);
  s.u = s.u + w * (k1.u + 2 * k2.u + 2 * k3.u + k4.u);
  s.v = s.v + w * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
  s.r = s.r + w * (k1.r + 2 * k2.r + 2 * k3.r + k4.r);
}

/// The same step, the heading's cosine and sine computed here.
template <class S, class P, class T>
inline void vesselStepRk4(const P& p, VesselStateT<S>& s, const BodyForceT<S>& f, T dt) {
  S c, sn;
  cosSin(s.psi, c, sn);
  vesselStepRk4(p, s, f, dt, c, sn);
}

/// Kinetic energy 1/2 nu^T M nu (J).
inline double kineticEnergy(const VesselParams& p, const VesselState& s) {
  return 0.5 * (p.m11 * s.u * s.u + p.m22 * s.v * s.v + p.m33 * s.r * s.r);
}

}  // namespace berth
