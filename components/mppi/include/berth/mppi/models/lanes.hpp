// SIMD lanes for the rollouts: one float lane per sample, kLanes samples per packet. The
// optimizer walks the samples in packets of kLanes so that every intermediate of the vessel
// model and of the costs is a fixed-size Eigen array living in registers — no allocation, no
// temporaries in memory.
#pragma once

#include "berth/core/vessel_model.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace berth::mppi {

inline constexpr int kLanes = 16;  // one AVX-512 register of floats
using Lane = Eigen::Array<float, kLanes, 1>;

/// The vessel parameters in float for the rollouts (same field names as VesselParams, so
/// the one model template `vesselStepRk4` reads either).
struct VesselParamsF {
  float m11 = 12.0f, m22 = 24.0f, m33 = 1.5f;
  float d11 = 6.0f, d22 = 8.0f, d33 = 1.35f;
  float d11q = 0.0f, d22q = 0.0f, d33q = 0.0f;
};

// Element-wise helpers that read the same for a Lane and a float.
inline Lane clampT(const Lane& x, float lo, float hi) { return x.max(lo).min(hi); }
inline Lane clampT(const Lane& x, const Lane& lo, const Lane& hi) { return x.max(lo).min(hi); }
inline float clampT(float x, float lo, float hi) { return std::min(std::max(x, lo), hi); }
inline Lane reluT(const Lane& x) { return x.max(0.0f); }
inline float reluT(float x) { return std::max(x, 0.0f); }

/// atan2 for packets (|error| < 1e-5 rad): a minimax polynomial on [0, 1] and octant fix-ups,
/// because atan2 has no vectorised Eigen form.
inline Lane atan2Lanes(const Lane& y, const Lane& x) {
  const Lane ax = x.abs(), ay = y.abs();
  const Lane mx = ax.max(ay), mn = ax.min(ay);
  const Lane a = mn / mx.max(1e-30f);
  const Lane s = a * a;
  Lane r = ((((((-0.0040540580f * s + 0.0218612288f) * s - 0.0559098861f) * s + 0.0964200441f) * s - 0.1390853351f) * s +
             0.1994653599f) * s - 0.3332985605f) * s * a + a;
  r = (ay > ax).select(1.57079637f - r, r);
  r = (x < 0.0f).select(3.14159274f - r, r);
  return (y < 0.0f).select(-r, r);
}

namespace detail {

// Eigen 3.4.0 computes cos and sin of a packet alike (psincos_float in
// Eigen/src/Core/arch/Default/GenericPacketMathFunctions.h): one range reduction by pi/2, both
// polynomials, then a select by quadrant; .cos() and .sin() each do all of it. This does it once
// for both, with the same operations in the same order, so the results are bit for bit those of
// .cos() and .sin() (test LanesTrig.CosSinEqualsEigensCosAndSinBitForBit). A packet with an
// |x| past Eigen's smaller huge-argument threshold goes to .cos() and .sin() themselves.
#if EIGEN_WORLD_VERSION == 3 && EIGEN_MAJOR_VERSION == 4 && EIGEN_MINOR_VERSION == 0 && \
    !defined(EIGEN_DONT_VECTORIZE)
inline constexpr bool kFusedCosSin = Eigen::internal::packet_traits<float>::Vectorizable &&
                                     Eigen::internal::packet_traits<float>::HasSin &&
                                     Eigen::internal::packet_traits<float>::HasCos;
#else
inline constexpr bool kFusedCosSin = false;
#endif

template <class Packet>
inline bool cosSinPacket(const Packet& x_in, Packet& c_out, Packet& s_out) {
  using namespace Eigen::internal;  // the packet primitives Eigen's own psincos_float uses
  using PacketI = typename unpacket_traits<Packet>::integer_packet;
  const Packet cst_rounding_magic = pset1<Packet>(12582912);
  const Packet cst_sign_mask = pset1frombits<Packet>(0x80000000u);
  Packet x = pabs(x_in);
  Packet y = pmul(x, pset1<Packet>(0.636619746685028076171875f));  // 2/pi
  Packet y_round = padd(y, cst_rounding_magic);
  EIGEN_OPTIMIZATION_BARRIER(y_round)
  PacketI y_int = preinterpret<PacketI>(y_round);
  y = psub(y_round, cst_rounding_magic);
#if defined(EIGEN_HAS_SINGLE_INSTRUCTION_MADD)
  const float huge_th = 71476.0625f;  // cos's; sin's is 117435.992f
  x = pmadd(y, pset1<Packet>(-1.57079601287841796875f), x);
  x = pmadd(y, pset1<Packet>(-3.1391647326017846353352069854736328125e-07f), x);
  x = pmadd(y, pset1<Packet>(-5.390302529957764765544681040410068817436695098876953125e-15f), x);
#else
  const float huge_th = 18838.f;  // cos's; sin's is 25966.f
  x = pmadd(y, pset1<Packet>(-1.5703125), x);
  EIGEN_OPTIMIZATION_BARRIER(x)
  x = pmadd(y, pset1<Packet>(-0.000483989715576171875), x);
  EIGEN_OPTIMIZATION_BARRIER(x)
  x = pmadd(y, pset1<Packet>(1.62865035235881805419921875e-07), x);
  x = pmadd(y, pset1<Packet>(5.5644315544167710640977020375430583953857421875e-11), x);
#endif
  if (predux_any(pcmp_le(pset1<Packet>(huge_th), pabs(x_in)))) return false;
  const Packet sin_sign = pand(pxor(x_in, preinterpret<Packet>(plogical_shift_left<30>(y_int))), cst_sign_mask);
  const Packet cos_sign =
      pand(preinterpret<Packet>(plogical_shift_left<30>(padd(y_int, pset1<PacketI>(1)))), cst_sign_mask);
  const Packet poly_mask = preinterpret<Packet>(pcmp_eq(pand(y_int, pset1<PacketI>(1)), pzero(y_int)));
  const Packet x2 = pmul(x, x);
  Packet y1 = pset1<Packet>(2.4372266125283204019069671630859375e-05f);
  y1 = pmadd(y1, x2, pset1<Packet>(-0.00138865201734006404876708984375f));
  y1 = pmadd(y1, x2, pset1<Packet>(0.041666619479656219482421875f));
  y1 = pmadd(y1, x2, pset1<Packet>(-0.5f));
  y1 = pmadd(y1, x2, pset1<Packet>(1.f));
  Packet y2 = pset1<Packet>(-0.0001959234114083702898469196984621021329076029360294342041015625f);
  y2 = pmadd(y2, x2, pset1<Packet>(0.0083326873655616851693794799871284340042620897293090820312500000f));
  y2 = pmadd(y2, x2, pset1<Packet>(-0.1666666203982298255503735617821803316473960876464843750000000000f));
  y2 = pmul(y2, x2);
  y2 = pmadd(y2, x, x);
  s_out = pxor(pselect(poly_mask, y2, y1), sin_sign);
  c_out = pxor(pselect(poly_mask, y1, y2), cos_sign);
  return true;
}

}  // namespace detail

/// cos(x) and sin(x) of a lane, equal bit for bit to x.cos() and x.sin(), in about the time of one.
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wignored-attributes"  // the vector type's alignment, as Eigen's own
#endif
inline void cosSinLanes(const Lane& x, Lane& c, Lane& s) {
  if constexpr (detail::kFusedCosSin) {
    using Packet = Eigen::internal::packet_traits<float>::type;
    constexpr int n = Eigen::internal::unpacket_traits<Packet>::size;
    static_assert(kLanes % n == 0, "a lane is whole packets");
    for (int i = 0; i < kLanes; i += n) {
      const Packet xp = Eigen::internal::ploadu<Packet>(x.data() + i);
      Packet cp, sp;
      if (detail::cosSinPacket(xp, cp, sp)) {
        Eigen::internal::pstoreu(c.data() + i, cp);
        Eigen::internal::pstoreu(s.data() + i, sp);
      } else {
        Eigen::internal::pstoreu(c.data() + i, Eigen::internal::pcos(xp));
        Eigen::internal::pstoreu(s.data() + i, Eigen::internal::psin(xp));
      }
    }
  } else {
    c = x.cos();
    s = x.sin();
  }
}
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

}  // namespace berth::mppi

namespace berth {
/// The vessel model's rollouts on lanes take both at once.
template <>
inline void cosSin<mppi::Lane>(const mppi::Lane& x, mppi::Lane& c, mppi::Lane& sn) {
  mppi::cosSinLanes(x, c, sn);
}

/// A lane made opaque in registers: an empty asm that takes and gives back each packet (x86: an
/// SSE/AVX register, "v"; aarch64: a SIMD register, "w"; elsewhere through memory).
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wignored-attributes"  // the vector type's alignment, as Eigen's own
#endif
template <>
inline void keepRounding<mppi::Lane>(mppi::Lane& x) {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__aarch64__)) && !defined(EIGEN_DONT_VECTORIZE)
  using Packet = Eigen::internal::packet_traits<float>::type;
  constexpr int n = Eigen::internal::unpacket_traits<Packet>::size;
  for (int i = 0; i < mppi::kLanes; i += n) {
    Packet p = Eigen::internal::ploadu<Packet>(x.data() + i);
#if defined(__x86_64__)
    asm volatile("" : "+v"(p));
#else
    asm volatile("" : "+w"(p));
#endif
    Eigen::internal::pstoreu(x.data() + i, p);
  }
#elif defined(__GNUC__)
  asm volatile("" : "+m"(x));
#else
  (void)x;
#endif
}
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
}  // namespace berth
