// Counter-based Gaussian noise: every value is a pure function of (seed, cycle, iteration,
// sample, step, thruster), so the draw does not depend on how samples are split over threads and
// any sample can be regenerated. 32-bit integer hashing (lowbias32 mixing) vectorises as plain
// loops; Box-Muller's log/sqrt/sin/cos run on Eigen packets.
#pragma once

#include "berth/mppi/models/lanes.hpp"

#include <cstdint>

namespace berth::mppi {

/// A well-mixing 32-bit integer hash (Wellons' lowbias32).
inline std::uint32_t hash32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

class CounterNoise {
 public:
  /// Key of one (seed, cycle, iteration): computed once per optimisation pass.
  static std::uint32_t passKey(std::uint64_t seed, std::uint64_t cycle, std::uint32_t iteration) {
    std::uint32_t h = hash32(std::uint32_t(seed) ^ 0x9e3779b9U);
    h = hash32(h ^ std::uint32_t(seed >> 32));
    h = hash32(h ^ std::uint32_t(cycle));
    h = hash32(h ^ std::uint32_t(cycle >> 32) ^ 0x85ebca6bU);
    return hash32(h ^ iteration);
  }

  /// Four standard normals (one per thruster) for samples first..first+kLanes-1 at `step`.
  static void normals4(std::uint32_t pass_key, std::uint32_t first_sample, std::uint32_t step, Lane out[4]) {
    alignas(64) float uni[4][kLanes];
    const std::uint32_t ks = hash32(pass_key ^ (step * 0x632be5abU + 0x1b873593U));
    for (int j = 0; j < 4; ++j) {
      const std::uint32_t kj = hash32(ks + std::uint32_t(j) * 0x9e3779b9U);
      // One hash per value: the sample index spread by an odd multiplier (a bijection), keyed by kj.
      for (int l = 0; l < kLanes; ++l) {
        const std::uint32_t h = hash32(((first_sample + std::uint32_t(l)) * 0x9e3779b1U) ^ kj);
        uni[j][l] = float(h >> 8) * (1.0f / 16777216.0f) + (0.5f / 16777216.0f);  // (0, 1)
      }
    }
    const Eigen::Map<const Lane> u0(uni[0]), u1(uni[1]), u2(uni[2]), u3(uni[3]);
    constexpr float kTwoPi = 6.28318530718f;
    const Lane ra = (-2.0f * u0.log()).sqrt(), rb = (-2.0f * u2.log()).sqrt();
    const Lane ta = kTwoPi * u1, tb = kTwoPi * u3;
    Lane ca, sa, cb, sb;
    cosSinLanes(ta, ca, sa);
    cosSinLanes(tb, cb, sb);
    out[0] = ra * ca;
    out[1] = ra * sa;
    out[2] = rb * cb;
    out[3] = rb * sb;
  }
};

}  // namespace berth::mppi
