#include "berth/mppi/optimizer.hpp"

#include "berth/mppi/tools/noise.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace berth::mppi {
namespace {

constexpr float kNoLimit = 1e30f;

VesselParamsF toFloat(const VesselParams& p) {
  return {float(p.m11), float(p.m22), float(p.m33), float(p.d11), float(p.d22), float(p.d33),
          float(p.d11q), float(p.d22q), float(p.d33q)};
}

ActuatorModelF makeActuators(const ThrusterLayout& layout, const OptimizerSettings& s) {
  ActuatorModelF a;
  const auto b = layout.allocationMatrix();
  for (int j = 0; j < 4; ++j) {
    const auto& t = layout.thrusters[j];
    for (int i = 0; i < 3; ++i) a.b[i][j] = float(b(i, j));
    a.f_min[j] = float(t.f_min);
    a.f_max[j] = float(t.f_max);
    a.lag_alpha[j] = t.time_constant > 0.0 ? float(1.0 - std::exp(-s.dt / t.time_constant)) : 1.0f;
    a.actual_step[j] = t.rate_limit > 0.0 ? float(t.rate_limit * s.dt) : kNoLimit;
    a.command_step[j] = s.thrust_rate_limit > 0.0 ? float(s.thrust_rate_limit * s.dt) : kNoLimit;
  }
  return a;
}

// The actual thrust after one step towards the command: lag, then the layout's rate limit — the
// same order as ThrusterLayout::updateActual. Works on packets and on floats.
template <class S>
inline void advanceActual(const ActuatorModelF& m, int j, S& actual, const S& command) {
  S next = actual + m.lag_alpha[j] * (command - actual);
  if (m.actual_step[j] < kNoLimit) next = clampT(next, actual - m.actual_step[j], actual + m.actual_step[j]);
  actual = next;
}

template <class S>
inline BodyForceT<S> bodyForce(const ActuatorModelF& m, const S a[4]) {
  BodyForceT<S> f;
  f.X = m.b[0][0] * a[0] + m.b[0][1] * a[1] + m.b[0][2] * a[2] + m.b[0][3] * a[3];
  f.Y = m.b[1][0] * a[0] + m.b[1][1] * a[1] + m.b[1][2] * a[2] + m.b[1][3] * a[3];
  f.N = m.b[2][0] * a[0] + m.b[2][1] * a[1] + m.b[2][2] * a[2] + m.b[2][3] * a[3];
  return f;
}

}  // namespace

Optimizer::Optimizer(const OptimizerSettings& settings, std::vector<std::shared_ptr<const Critic>> critics,
                     const VesselParams& vessel, const ThrusterLayout& layout, const Footprint& footprint)
    : s_(settings),
      vessel_(toFloat(vessel)),
      act_(makeActuators(layout, settings)),
      half_length_(float(0.5 * footprint.length)),
      half_beam_(float(0.5 * footprint.beam)),
      k_((std::max(settings.samples, 1) + kLanes - 1) / kLanes * kLanes),
      t_(std::max(settings.horizon, 1)),
      blocks_((k_ / kLanes + kBlockPackets - 1) / kBlockPackets),
      pool_(settings.threads),
      lambda_(settings.lambda) {
  for (auto& c : critics) {
    if (c && c->enabled()) critics_.push_back(std::move(c));
  }
  u_.assign(std::size_t(t_) * 4 * k_, 0.0f);
  block_sums_.assign(std::size_t(blocks_) * t_ * 4, 0.0f);
  nominal_.assign(std::size_t(t_) * 4, 0.0f);
  costs_ = Eigen::ArrayXf::Zero(k_);
  weights_ = Eigen::ArrayXf::Constant(k_, 1.0f / float(k_));
  if (s_.smoothing) sg_ = SavitzkyGolay(s_.smoothing_window, s_.smoothing_order);
  history_.assign(std::size_t(4) * std::max(sg_.halfWindow(), 1), 0.0f);
  scratch_.assign(std::size_t(t_) + 2 * sg_.halfWindow() + 8, 0.0f);
}

void Optimizer::reset(const Thrusts& fill) {
  for (int t = 0; t < t_; ++t) {
    for (int j = 0; j < 4; ++j) nominal_[std::size_t(t) * 4 + j] = float(fill[j]);
  }
  const int h = std::max(sg_.halfWindow(), 1);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < h; ++i) history_[std::size_t(j) * h + i] = float(fill[j]);
  }
  shift_next_ = false;
}

void Optimizer::restart() {
  reset(Thrusts{});
  lambda_ = s_.lambda;
  ess_fraction_ = 0.0;
  best_cost_ = 0.0;
  dist_fx_ = dist_fy_ = dist_n_ = 0.0f;
  costs_.setZero();
  weights_.setConstant(1.0f / float(k_));
  setThrusterHealth(health_);
}

void Optimizer::setThrusterHealth(const ThrusterHealth& health) {
  health_ = health;
  for (int t = 0; t < t_; ++t) {
    for (int j = 0; j < 4; ++j) {
      if (health_.failed[j]) nominal_[std::size_t(t) * 4 + j] = float(health_.stuck[j]);
    }
  }
}

void Optimizer::addToNominal(const Thrusts& delta) {
  for (int t = 0; t < t_; ++t) {
    for (int j = 0; j < 4; ++j) {
      float& u = nominal_[std::size_t(t) * 4 + j];
      if (!health_.failed[j]) u = clampT(u + float(delta[j]), act_.f_min[j], act_.f_max[j]);
    }
  }
}

Thrusts Optimizer::firstCommand() const {
  return {nominal_[0], nominal_[1], nominal_[2], nominal_[3]};
}

void Optimizer::optimize(const VesselState& state, const Thrusts& actual,
                         const Thrusts& previous_command, const DockContext& dock, std::uint64_t cycle,
                         float noise_scale) {
  if (shift_next_) {
    std::copy(nominal_.begin() + 4, nominal_.end(), nominal_.begin());
  }
  shift_next_ = true;
  // Applied-command history (oldest first) pads the smoothing window.
  const int h = std::max(sg_.halfWindow(), 1);
  for (int j = 0; j < 4; ++j) {
    float* hist = &history_[std::size_t(j) * h];
    std::copy(hist + 1, hist + h, hist);
    hist[h - 1] = float(previous_command[j]);
  }
  const int packets = k_ / kLanes;
  for (int it = 0; it < std::max(s_.iterations, 1); ++it) {
    const std::uint32_t key = CounterNoise::passKey(s_.seed, cycle, std::uint32_t(it));
    // One packet per chunk: the caller and the worker meet within a packet's time (~20 us).
    pool_.run(
        packets,
        [&](int begin, int end) {
          for (int p = begin; p < end; ++p) rolloutPacket(p, key, state, actual, previous_command, dock, noise_scale);
        },
        1);
    updateWeights();
    // The caller takes blocks from the front and the worker from the back, as with the packets
    // just rolled out: each mostly sums the commands it wrote, from its own cache.
    pool_.run(blocks_, [&](int begin, int end) { sumBlocks(begin, end); }, 1);
    updateNominal();
    smoothAndClamp(previous_command);
  }
}

void Optimizer::rolloutPacket(int packet, std::uint32_t pass_key, const VesselState& st,
                              const Thrusts& actual, const Thrusts& previous_command,
                              const DockContext& dock, float noise_scale) {
  const int k0 = packet * kLanes;
  VesselStateT<Lane> s{Lane::Constant(float(st.x)), Lane::Constant(float(st.y)), Lane::Constant(float(st.psi)),
                            Lane::Constant(float(st.u)), Lane::Constant(float(st.v)), Lane::Constant(float(st.r))};
  Lane a[4], prev[4];
  for (int j = 0; j < 4; ++j) {
    a[j] = Lane::Constant(float(health_.failed[j] ? health_.stuck[j] : actual[j]));
    prev[j] = Lane::Constant(float(previous_command[j]));
  }
  // Kept samples: the first `nominal_samples` carry no noise, the next `zero_samples` command 0.
  Lane noise_on, keep;
  for (int l = 0; l < kLanes; ++l) {
    const int k = k0 + l;
    noise_on[l] = k < s_.nominal_samples || k < s_.nominal_samples + s_.zero_samples ? 0.0f : 1.0f;
    keep[l] = (k >= s_.nominal_samples && k < s_.nominal_samples + s_.zero_samples) ? 0.0f : 1.0f;
  }
  float sigma[4], ctrl_w[4];
  for (int j = 0; j < 4; ++j) {
    sigma[j] = float(s_.noise_std[j]) * noise_scale;
    ctrl_w[j] = sigma[j] > 0.0f ? float(s_.control_cost_gamma) / (sigma[j] * sigma[j]) : 0.0f;
  }
  const float dt = float(s_.dt);
  Lane cost = Lane::Zero();
  Lane z[4];
  // cos/sin of the heading at the start of each step, for the world-frame disturbance force.
  Lane cps = Lane::Constant(std::cos(float(st.psi))), sps = Lane::Constant(std::sin(float(st.psi)));
  const bool disturbed = dist_fx_ != 0.0f || dist_fy_ != 0.0f || dist_n_ != 0.0f;
  for (int t = 0; t < t_; ++t) {
    CounterNoise::normals4(pass_key, std::uint32_t(k0), std::uint32_t(t), z);
    for (int j = 0; j < 4; ++j) {
      if (health_.failed[j]) {  // the drive ignores its command: command and thrust stay stuck
        Eigen::Map<Lane, Eigen::Aligned64>(&u_[packetRow(packet, t * 4 + j)]).setConstant(float(health_.stuck[j]));
        continue;
      }
      const float nom = nominal_[std::size_t(t) * 4 + j];
      Lane u = (nom + sigma[j] * noise_on * z[j]) * keep;
      u = clampT(u, act_.f_min[j], act_.f_max[j]);
      if (act_.command_step[j] < kNoLimit) u = clampT(u, prev[j] - act_.command_step[j], prev[j] + act_.command_step[j]);
      prev[j] = u;
      Eigen::Map<Lane, Eigen::Aligned64> out(&u_[packetRow(packet, t * 4 + j)]);
      out = u;
      if (ctrl_w[j] > 0.0f) cost += (ctrl_w[j] * nom) * (u - nom);
      advanceActual(act_, j, a[j], u);
    }
    BodyForceT<Lane> f = bodyForce(act_, a);
    if (disturbed) {
      f.X += cps * dist_fx_ + sps * dist_fy_;
      f.Y += cps * dist_fy_ - sps * dist_fx_;
      f.N += dist_n_;
    }
    // The heading's cosine and sine after the last step (the critics') start this one.
    if (t == 0) {
      vesselStepRk4(vessel_, s, f, dt);
    } else {
      vesselStepRk4(vessel_, s, f, dt, cps, sps);
    }
    Lane cp, sp;
    cosSinLanes(s.psi, cp, sp);
    cps = cp;
    sps = sp;
    const Lane dx = s.x - dock.cx, dy = s.y - dock.cy;
    const Lane xd = dock.cos_psi * dx + dock.sin_psi * dy;
    const Lane yd = -dock.sin_psi * dx + dock.cos_psi * dy;
    const Lane ce = cp * dock.cos_berth + sp * dock.sin_berth;
    const Lane se = sp * dock.cos_berth - cp * dock.sin_berth;
    const Lane dg = (dx.square() + dy.square()).sqrt();
    const Lane de = ((s.x - dock.ex).square() + (s.y - dock.ey).square()).sqrt();
    const CriticData data{s.x, s.y, s.psi, s.u, s.v, s.r, cp, sp, xd, yd, ce, se, dg, de, dock,
                          half_length_, half_beam_, t, t_, t == t_ - 1};
    for (const auto& c : critics_) c->score(data, cost);
  }
  // A diverged rollout must not win or poison the weights.
  cost = cost.isFinite().select(cost, 1e30f);
  costs_.segment<kLanes>(k0) = cost;
}

double Optimizer::computeWeights(const Eigen::ArrayXf& costs, double lambda, Eigen::ArrayXf& weights) {
  const float smin = costs.minCoeff();
  weights = (-(costs - smin) * float(1.0 / lambda)).exp();
  const float sum = weights.sum();
  weights /= sum;
  return 1.0 / (double(weights.square().sum()) * double(costs.size()));
}

void Optimizer::updateWeights() {
  best_cost_ = costs_.minCoeff();
  if (!s_.adaptive_lambda) {
    ess_fraction_ = computeWeights(costs_, lambda_, weights_);
    return;
  }
  // ESS grows with lambda: bracket the target from last cycle's lambda by factors of 2, then
  // bisect in log(lambda). Usually a handful of evaluations, each a K-long exp.
  const double target = s_.target_ess_fraction, tol = 0.1 * target;
  double lam = std::clamp(lambda_, s_.lambda_min, s_.lambda_max);
  double ess = computeWeights(costs_, lam, weights_);
  double lo = 0.0, hi = 0.0;
  bool has_lo = false, has_hi = false;
  for (int i = 0; i < 40 && std::abs(ess - target) > tol; ++i) {
    if (ess < target) {
      lo = lam;
      has_lo = true;
    } else {
      hi = lam;
      has_hi = true;
    }
    const double next = std::clamp(has_lo && has_hi ? std::sqrt(lo * hi) : (ess < target ? 2.0 * lam : 0.5 * lam),
                                   s_.lambda_min, s_.lambda_max);
    if (next == lam) break;  // at a bound
    lam = next;
    ess = computeWeights(costs_, lam, weights_);
  }
  lambda_ = lam;
  ess_fraction_ = ess;
}

void Optimizer::sumBlocks(int b_begin, int b_end) {
  const int packets = k_ / kLanes, rows = t_ * 4;
  for (int b = b_begin; b < b_end; ++b) {
    const int p0 = b * kBlockPackets, p1 = std::min(packets, p0 + kBlockPackets);
    float* sums = &block_sums_[std::size_t(b) * rows];
    // Lane-wise accumulation over the block's packets, then one horizontal sum per row.
    for (int r = 0; r < rows; ++r) {
      Lane acc = Lane::Zero();
      for (int p = p0; p < p1; ++p) {
        const Eigen::Map<const Lane, Eigen::Aligned64> u(&u_[packetRow(p, r)]);
        acc += u * weights_.segment<kLanes>(p * kLanes);
      }
      sums[r] = acc.sum();
    }
  }
}

void Optimizer::updateNominal() {
  const int rows = t_ * 4;
  Eigen::Map<Eigen::ArrayXf> nominal(nominal_.data(), rows);
  nominal = Eigen::Map<const Eigen::ArrayXf>(block_sums_.data(), rows);
  for (int b = 1; b < blocks_; ++b) {
    nominal += Eigen::Map<const Eigen::ArrayXf>(&block_sums_[std::size_t(b) * rows], rows);
  }
}

void Optimizer::smoothAndClamp(const Thrusts& previous_command) {
  if (s_.smoothing) {
    const int h = sg_.halfWindow();
    for (int j = 0; j < 4; ++j) sg_.apply(&nominal_[j], t_, 4, &history_[std::size_t(j) * h], scratch_.data());
  }
  // Limits again: smoothing (and float rounding) must not leave the feasible set.
  for (int j = 0; j < 4; ++j) {
    float prev = float(previous_command[j]);
    for (int t = 0; t < t_; ++t) {
      float& u = nominal_[std::size_t(t) * 4 + j];
      if (health_.failed[j]) {
        u = float(health_.stuck[j]);
        continue;
      }
      u = clampT(u, act_.f_min[j], act_.f_max[j]);
      if (act_.command_step[j] < kNoLimit) u = clampT(u, prev - act_.command_step[j], prev + act_.command_step[j]);
      prev = u;
    }
  }
}

namespace {
template <class GetU>
std::vector<Pose2> rolloutScalar(const VesselParamsF& vp, const ActuatorModelF& act, int horizon, float dt,
                                 const VesselState& st, const Thrusts& actual, const float dist[3],
                                 const ThrusterHealth& health, GetU get_u) {
  VesselStateT<float> s{float(st.x), float(st.y), float(st.psi), float(st.u), float(st.v), float(st.r)};
  float a[4];
  for (int j = 0; j < 4; ++j) a[j] = float(health.failed[j] ? health.stuck[j] : actual[j]);
  std::vector<Pose2> poses;
  poses.reserve(horizon);
  for (int t = 0; t < horizon; ++t) {
    for (int j = 0; j < 4; ++j) {
      if (!health.failed[j]) advanceActual(act, j, a[j], get_u(t, j));
    }
    BodyForceT<float> f = bodyForce(act, a);
    const float c = std::cos(s.psi), sn = std::sin(s.psi);
    f.X += c * dist[0] + sn * dist[1];
    f.Y += c * dist[1] - sn * dist[0];
    f.N += dist[2];
    vesselStepRk4(vp, s, f, dt);
    poses.push_back({s.x, s.y, wrapAngle(s.psi)});
  }
  return poses;
}
}  // namespace

std::vector<Pose2> Optimizer::rolloutNominal(const VesselState& state, const Thrusts& actual) const {
  const float dist[3] = {dist_fx_, dist_fy_, dist_n_};
  return rolloutScalar(vessel_, act_, t_, float(s_.dt), state, actual, dist, health_,
                       [&](int t, int j) { return nominal_[std::size_t(t) * 4 + j]; });
}

std::vector<Pose2> Optimizer::rolloutSample(const VesselState& state, const Thrusts& actual, int k) const {
  const float dist[3] = {dist_fx_, dist_fy_, dist_n_};
  return rolloutScalar(vessel_, act_, t_, float(s_.dt), state, actual, dist, health_,
                       [&](int t, int j) { return sampleCommand(k, t, j); });
}

}  // namespace berth::mppi
