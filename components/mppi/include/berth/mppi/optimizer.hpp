// The MPPI core (eqs. 1-5): K thrust sequences sampled around the warm-started nominal, rolled
// out through the thrusters (limits, rate limit, lag) and the one vessel model, scored by the
// critics, weighted by exp(-(S - S_min) / lambda), averaged. No allocation after construction.
//
// Data layout: commands are stored packet-major: packet p = k / kLanes holds its T x 4 x kLanes
// block contiguously, U[((p * T + t) * 4 + j) * kLanes + k % kLanes]. Rollouts walk one packet
// through all T steps (states in registers) and write its commands to one contiguous 16 KB run
// (T = 64); packets are split over the thread pool. The weighted mean (eq. 5) is summed per fixed
// block of kBlockPackets packets, on the thread that most likely rolled that block out (its data
// is still in that core's cache), then the block sums are added in block order. Noise is keyed by
// (seed, cycle, iteration, sample, step) and the blocks depend on K only, so the result does not
// depend on the number of threads.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/mppi/critics/critic.hpp"
#include "berth/mppi/models/control_result.hpp"
#include "berth/mppi/models/controller_config.hpp"
#include "berth/mppi/models/dock.hpp"
#include "berth/mppi/models/lanes.hpp"
#include "berth/mppi/models/thruster_health.hpp"
#include "berth/mppi/tools/savitzky_golay.hpp"
#include "berth/mppi/tools/thread_pool.hpp"
#include "berth/core/thrusters.hpp"
#include "berth/core/vessel_model.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace berth::mppi {

/// Float thruster model for the rollouts, made once from the ThrusterLayout.
struct ActuatorModelF {
  std::array<std::array<float, 4>, 3> b{};  ///< allocation matrix
  std::array<float, 4> f_min{}, f_max{};
  std::array<float, 4> lag_alpha{};   ///< 1 - exp(-dt / T); 1 without lag
  std::array<float, 4> actual_step{}; ///< max |change| of the actual thrust per step (layout)
  std::array<float, 4> command_step{}; ///< max |change| of the command per step (settings)
};

class Optimizer {
 public:
  Optimizer(const OptimizerSettings& settings, std::vector<std::shared_ptr<const Critic>> critics,
            const VesselParams& vessel, const ThrusterLayout& layout, const Footprint& footprint);

  /// One cycle: shift the nominal by one step, then `iterations` MPPI updates.
  /// `previous_command` is the command applied in the last cycle (start of the rate limit),
  /// `noise_scale` multiplies the configured noise.
  void optimize(const VesselState& state, const Thrusts& actual, const Thrusts& previous_command,
                const DockContext& dock, std::uint64_t cycle, float noise_scale = 1.0f);

  /// An estimated external force held over the horizon: world-frame force (N) and yaw moment
  /// (N m), e.g. from a disturbance observer. Zero by default.
  void setDisturbance(double fx_world, double fy_world, double n_body) {
    dist_fx_ = float(fx_world);
    dist_fy_ = float(fy_world);
    dist_n_ = float(n_body);
  }

  /// Failed thrusters are held at their stuck value in every rollout (command and thrust), so the
  /// optimum uses the others. All healthy by default.
  void setThrusterHealth(const ThrusterHealth& health);
  const ThrusterHealth& thrusterHealth() const { return health_; }

  /// Adds `delta` to every step of the nominal sequence (e.g. the allocation of a change of the
  /// disturbance estimate, so the warm start already counters it); failed thrusters stay stuck.
  void addToNominal(const Thrusts& delta);

  /// Sets the whole nominal sequence to `fill` (e.g. after a mode change); no shift next time.
  void reset(const Thrusts& fill);
  /// Everything back to how the constructor left it (a new episode): zero nominal sequence and
  /// smoothing history, the configured temperature (lambda adapts from cycle to cycle), no
  /// disturbance; the thruster health stays (setThrusterHealth).
  void restart();

  Thrusts firstCommand() const;
  int samples() const { return k_; }
  int horizon() const { return t_; }
  float nominal(int step, int thruster) const { return nominal_[std::size_t(step) * 4 + thruster]; }
  float sampleCommand(int sample, int step, int thruster) const {
    return u_[packetRow(sample / kLanes, step * 4 + thruster) + sample % kLanes];
  }
  const Eigen::ArrayXf& costs() const { return costs_; }
  const Eigen::ArrayXf& weights() const { return weights_; }
  double lambda() const { return lambda_; }
  double essFraction() const { return ess_fraction_; }
  double bestCost() const { return best_cost_; }
  const OptimizerSettings& settings() const { return s_; }

  /// Poses along the nominal sequence from `state` (for the optimal trajectory).
  std::vector<Pose2> rolloutNominal(const VesselState& state, const Thrusts& actual) const;
  /// Poses of stored sample k from the last iteration.
  std::vector<Pose2> rolloutSample(const VesselState& state, const Thrusts& actual, int k) const;

  /// Weights of eq. 4 for given costs and lambda (min-cost shift); returns the ESS fraction.
  static double computeWeights(const Eigen::ArrayXf& costs, double lambda, Eigen::ArrayXf& weights);

 private:
  void rolloutPacket(int packet, std::uint32_t pass_key, const VesselState& state, const Thrusts& actual,
                     const Thrusts& previous_command, const DockContext& dock, float noise_scale);
  /// Index in u_ of the kLanes commands of `packet` at row `step * 4 + thruster` (the layout).
  std::size_t packetRow(int packet, int row) const { return (std::size_t(packet) * t_ * 4 + row) * kLanes; }
  void updateWeights();
  /// Weighted sums of eq. 5 over the samples of blocks [b_begin, b_end), into block_sums_.
  void sumBlocks(int b_begin, int b_end);
  /// Nominal = the block sums added in block order (independent of the thread count).
  void updateNominal();
  void smoothAndClamp(const Thrusts& previous_command);

  OptimizerSettings s_;
  std::vector<std::shared_ptr<const Critic>> critics_;
  VesselParamsF vessel_;
  ActuatorModelF act_;
  float half_length_, half_beam_;
  int k_, t_;
  float dist_fx_ = 0.0f, dist_fy_ = 0.0f, dist_n_ = 0.0f;  // see setDisturbance()
  ThrusterHealth health_;
  /// Packets per block of the weighted mean: fixed, so the summation order depends on K only.
  static constexpr int kBlockPackets = 8;
  using AlignedFloats = std::vector<float, Eigen::aligned_allocator<float>>;
  int blocks_;
  AlignedFloats u_;           ///< sampled commands, packet-major (see above)
  AlignedFloats block_sums_;  ///< per block: T x 4 weighted sums
  std::vector<float> nominal_;  ///< T x 4
  Eigen::ArrayXf costs_, weights_;
  std::vector<float> history_;  ///< last applied commands per thruster (smoothing pad), 4 x half
  std::vector<float> scratch_;
  SavitzkyGolay sg_;
  ThreadPool pool_;
  double lambda_;
  double ess_fraction_ = 0.0;
  double best_cost_ = 0.0;
  bool shift_next_ = false;
};

}  // namespace berth::mppi
