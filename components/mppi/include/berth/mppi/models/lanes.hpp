// SIMD lanes for the rollouts: one float lane per sample, kLanes samples per packet. The
// optimizer walks the samples in packets of kLanes so that every intermediate of the vessel
// model and of the costs is a fixed-size Eigen array living in registers — no allocation, no
// temporaries in memory.
#pragma once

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

}  // namespace berth::mppi
