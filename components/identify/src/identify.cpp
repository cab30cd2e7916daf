// The identification (identify.hpp): equation-error guess, then Ceres multiple shooting.
// The only unit of berth_identify_lib that includes Ceres. It is compiled for the architecture's
// baseline, as Debian's Ceres is (components/identify/CMakeLists.txt), while berth_core may be
// built with -march=native: so no Eigen type whose alignment depends on the flags crosses into
// or out of this file (the allocation matrix is rebuilt here as plain doubles; the small least
// squares of the first guess is solved by hand). The stages before and after the fit are in
// identify_guess.cpp and identify_holdout.cpp, the model they share in identify_model.hpp.
#include "identify_model.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

namespace berth::identify {

using namespace detail;

namespace {

// One multiple-shooting window: integrate from its free initial velocity nu0; residuals are the
// weighted differences to the measured velocities at every sample of the window.
struct WindowResidual {
  const Recording* rec;
  const std::vector<CommandSample>* cmds;
  Allocation B;
  std::size_t first, last;  // odom sample range [first, last]
  std::array<double, 3> weight;

  template <class T>
  bool operator()(const T* theta, const T* nu0, T* res) const {
    const ModelParams<T> p = modelFrom(theta);
    const auto& o = rec->odom;
    LagTrack<T> lag(*cmds, o[first].t - kHistoryS, theta[9], rec->measured_thrust, driveCommands(*rec));
    T nu[3] = {nu0[0], nu0[1], nu0[2]};
    std::size_t n = 0;
    for (std::size_t i = first;; ++i) {
      res[n++] = (nu[0] - o[i].u) * weight[0];
      res[n++] = (nu[1] - o[i].v) * weight[1];
      res[n++] = (nu[2] - o[i].r) * weight[2];
      if (i == last) break;
      stepVelocity(p, nu, lag, B, o[i].t, o[i + 1].t - o[i].t);
    }
    return true;
  }
};

// The training part odom[0, split) cut into windows of at most window_s (at least 5 samples).
std::vector<std::pair<std::size_t, std::size_t>> shootingWindows(const std::vector<VelocitySample>& o,
                                                                 std::size_t split, double window_s) {
  std::vector<std::pair<std::size_t, std::size_t>> windows;
  for (std::size_t a = 0; a + 5 < split;) {
    std::size_t b = a;
    while (b + 1 < split && o[b + 1].t - o[a].t <= window_s) ++b;
    if (b - a >= 4) windows.emplace_back(a, b);
    a = b + 1;
  }
  return windows;
}

// One residual block per window, each with its own initial velocity in nu0 (which the problem
// points into: reserved here, so it must outlive the problem unchanged).
void addWindowResiduals(ceres::Problem& problem, const Recording& rec, const std::vector<CommandSample>& cmds,
                        const ThrusterLayout& thrusters, const IdentifyOptions& opt,
                        const std::vector<std::pair<std::size_t, std::size_t>>& windows,
                        const std::array<double, 3>& weight, std::array<double, kParameterCount>& theta,
                        std::vector<std::array<double, 3>>& nu0) {
  const auto& o = rec.odom;
  nu0.reserve(windows.size());
  for (const auto& [a, b] : windows) {
    nu0.push_back({o[a].u, o[a].v, o[a].r});
    auto* fn = new WindowResidual{&rec, &cmds, Allocation(thrusters), a, b, weight};
    auto* cost = new ceres::AutoDiffCostFunction<WindowResidual, ceres::DYNAMIC, kParameterCount, 3>(
        fn, static_cast<int>(3 * (b - a + 1)));
    problem.AddResidualBlock(cost, new ceres::HuberLoss(opt.huber_delta), theta.data(), nu0.back().data());
  }
}

// The parameters' bounds, and the ones held at their start value; returns the held indices.
std::vector<int> boundParameters(ceres::Problem& problem, std::array<double, kParameterCount>& theta,
                                 const IdentifyOptions& opt) {
  for (int i = 0; i < 3; ++i) problem.SetParameterLowerBound(theta.data(), i, 1e-3);
  for (int i = 3; i < 9; ++i) problem.SetParameterLowerBound(theta.data(), i, 0.0);
  problem.SetParameterLowerBound(theta.data(), 9, 1e-3);
  problem.SetParameterUpperBound(theta.data(), 9, kMaxTimeConstant);
  std::vector<int> fixed;
  if (!opt.fit_quadratic_damping) {
    for (int i = 6; i < 9; ++i) fixed.push_back(i);
  }
  if (!opt.fit_time_constant) fixed.push_back(9);
  if (!fixed.empty()) problem.SetManifold(theta.data(), new ceres::SubsetManifold(kParameterCount, fixed));
  return fixed;
}

ceres::Solver::Summary solveProblem(ceres::Problem& problem, const IdentifyOptions& opt) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_SCHUR;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = 2;
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return summary;
}

// A solve whose result may be used: Ceres says so, and the cost and every parameter are finite.
bool fitUsable(const ceres::Solver::Summary& summary, const std::array<double, kParameterCount>& theta) {
  if (!summary.IsSolutionUsable() || !std::isfinite(summary.final_cost)) return false;
  return std::all_of(theta.begin(), theta.end(), [](double x) { return std::isfinite(x); });
}

std::string fitFailure(const ceres::Solver::Summary& summary) {
  return "the fit of the masses, damping and time constant failed (Ceres: " + summary.message +
         "): the start the data give makes the model's integration diverge, so the recording does not pin the "
         "model down; record a longer excitation that drives surge, sway and yaw harder, or start from "
         "identify.start.* with identify.start_from_parameters";
}

// Standard deviations: Ceres' covariance of theta (the window states marginalised), scaled by
// the residual variance (the weights are only relative). Held parameters get 0; where the
// covariance fails the fitted ones keep their NaN.
void parameterDeviations(ceres::Problem& problem, std::array<double, kParameterCount>& theta,
                         const std::vector<int>& fixed, const ceres::Solver::Summary& summary, IdentifyResult& res) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  co.min_reciprocal_condition_number = 1e-14;
  co.num_threads = 2;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{theta.data(), theta.data()}};
  if (!cov.Compute(blocks, &problem)) return;
  double c[kParameterCount * kParameterCount];
  if (!cov.GetCovarianceBlockInTangentSpace(theta.data(), theta.data(), c)) return;
  const double dof = std::max(1.0, static_cast<double>(summary.num_residuals - summary.num_parameters));
  const double s2 = 2.0 * summary.final_cost / dof;
  int k = 0;
  for (int i = 0; i < kParameterCount; ++i) {
    if (!res.fitted[static_cast<std::size_t>(i)]) {
      res.stddev[static_cast<std::size_t>(i)] = 0.0;
      continue;
    }
    const int tangent = static_cast<int>(kParameterCount - fixed.size());
    res.stddev[static_cast<std::size_t>(i)] = std::sqrt(std::max(0.0, c[k * tangent + k] * s2));
    ++k;
  }
}

}  // namespace

IdentifyResult identifyVessel(const Recording& rec, const ThrusterLayout& thrusters, const IdentifyOptions& options,
                              const VesselParams* initial) {
  const auto wall0 = std::chrono::steady_clock::now();
  IdentifyOptions opt = options;
  // Measured thrust is the model's input as it is: no lag, so no time constant to identify.
  if (rec.measured_thrust) opt.fit_time_constant = false;
  checkInput(rec, opt);
  const auto& o = rec.odom;
  const double t0 = o.front().t, duration = o.back().t - t0;
  const double t_split = t0 + (1.0 - opt.holdout_fraction) * duration;
  std::size_t split = 0;
  while (split < o.size() && o[split].t < t_split) ++split;
  const auto cmds = inputThrusts(rec, thrusters, t0 - kHistoryS);
  const double tau0 = std::clamp(opt.initial_time_constant, 1e-3, kMaxTimeConstant);
  const auto forces = forcesAt(rec, cmds, thrusters, tau0);
  checkExcitation(rec, forces, split, thrusters, opt);

  IdentifyResult res;
  std::array<double, kParameterCount> theta = startParameters(rec, forces, split, tau0, opt, initial);
  const std::array<double, 3> weight = residualWeights(o, split);

  ceres::Problem problem;
  std::vector<std::array<double, 3>> nu0;
  const auto windows = shootingWindows(o, split, opt.window_s);
  addWindowResiduals(problem, rec, cmds, thrusters, opt, windows, weight, theta, nu0);
  if (windows.size() < 3) throw InsufficientData("the training part holds fewer than 3 windows of data");
  const std::vector<int> fixed = boundParameters(problem, theta, opt);
  const ceres::Solver::Summary summary = solveProblem(problem, opt);
  // A start that makes the integration diverge (Ceres stops at once) or a solve that broke down:
  // an error, never the unsolved start as the fit nor a covariance of non-finite Jacobians. (A
  // retry from a slower, damping-only start was tried: it converged to a wrong minimum.)
  if (!fitUsable(summary, theta)) throw InsufficientData(fitFailure(summary));
  res.iterations = static_cast<int>(summary.iterations.size());
  res.windows = static_cast<int>(windows.size());

  for (int i = 0; i < kParameterCount; ++i) {
    res.value[static_cast<std::size_t>(i)] = theta[static_cast<std::size_t>(i)];
    res.fitted[static_cast<std::size_t>(i)] = std::find(fixed.begin(), fixed.end(), i) == fixed.end();
    res.stddev[static_cast<std::size_t>(i)] = std::numeric_limits<double>::quiet_NaN();
  }
  parameterDeviations(problem, theta, fixed, summary, res);
  res.vessel = vesselFrom(theta.data());
  res.time_constant = theta[9];
  res.measured_thrust = rec.measured_thrust;
  res.train_s = split > 0 ? o[split - 1].t - t0 : 0.0;
  res.holdout_s = o.back().t - (split < o.size() ? o[split].t : o.back().t);

  warnAboutParameters(res);
  evaluateHeldOut(rec, cmds, thrusters, split, opt, res);
  res.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace berth::identify
