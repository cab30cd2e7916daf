// Rng: the one random generator of the simulator — xoshiro256** seeded through splitmix64, with
// its own uniform and Box-Muller normal, so a seed gives the same numbers with every compiler and
// standard library (std::normal_distribution is implementation-defined). Every random draw of the
// sim (LiDAR noise, odometry noise, gusts, wave phases, start poses) comes from one of these.
//
// Independent streams: Rng(seed, stream) gives decorrelated sequences for the same seed, so adding
// a draw in one consumer (say the LiDAR) never shifts the numbers another (the wind) sees.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace berth {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1, std::uint64_t stream = 0) { reseed(seed, stream); }

  void reseed(std::uint64_t seed, std::uint64_t stream = 0) {
    std::uint64_t sm = seed ^ (0xD1B54A32D192ED03ull * (stream + 1));
    for (auto& w : s_) w = splitmix64(sm);
    has_spare_ = false;
  }

  /// Next raw 64-bit value (xoshiro256**).
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Standard normal (Box-Muller; the second value of each pair is kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log never sees 0
    const double u2 = uniform();
    const double rad = std::sqrt(-2.0 * std::log(u1));
    const double ang = 2.0 * std::numbers::pi * u2;
    spare_ = rad * std::sin(ang);
    has_spare_ = true;
    return rad * std::cos(ang);
  }
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Stream ids, one per consumer of a simulator seed (see the file comment).
namespace rng_stream {
inline constexpr std::uint64_t kLidar = 1;
inline constexpr std::uint64_t kOdometry = 2;
inline constexpr std::uint64_t kDisturbance = 3;
inline constexpr std::uint64_t kStartPose = 4;
// Simulator realism (berth/sim/realism.hpp), one stream per error model.
inline constexpr std::uint64_t kPlantMismatch = 5;
inline constexpr std::uint64_t kNavBias = 6;
inline constexpr std::uint64_t kNavJumps = 7;
inline constexpr std::uint64_t kLidarDropout = 8;
inline constexpr std::uint64_t kLidarSpray = 9;
inline constexpr std::uint64_t kThrusterFault = 10;
}  // namespace rng_stream

}  // namespace berth
