// The one translation unit that includes Ceres: robust line refinement (5a) and the template
// pose fit with covariance (5b).
#include "berth/perception/dock_model.hpp"
#include "berth/perception/wall_fit.hpp"

#include "template_residual.hpp"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <type_traits>

namespace berth::perception {
namespace {

// Analytic costs. The sine and cosine of the angle parameter are shared by all residuals of one
// evaluation (Ceres evaluates them in turn with the same parameters: num_threads = 1).
struct SharedTrig {
  double angle = std::numeric_limits<double>::quiet_NaN(), c = 1.0, s = 0.0;
  void at(double a) {
    if (a != angle) {
      angle = a;
      c = std::cos(a);
      s = std::sin(a);
    }
  }
};

class LineCost final : public ceres::SizedCostFunction<1, 2> {
 public:
  LineCost(double x, double y, SharedTrig* trig) : x_(x), y_(y), trig_(trig) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    trig_->at(p[0][0]);
    const double c = trig_->c, s = trig_->s;
    r[0] = c * x_ + s * y_ - p[0][1];
    if (J && J[0]) {
      J[0][0] = -s * x_ + c * y_;
      J[0][1] = -1.0;
    }
    return true;
  }

 private:
  double x_, y_;
  SharedTrig* trig_;
};

// The residual of the point (x, y) for the dock at `pose` (x, y, theta), its gradient with
// respect to the pose into jp[3] when given, and with respect to the half width into g_hw.
double templatePointResidual(const DockTemplate& tpl, const std::array<double, 3>& side, double x, double y,
                             const double* pose, SharedTrig& trig, double* jp, double* g_hw) {
  trig.at(pose[2]);
  const double c = trig.c, s = trig.s;
  const double dx = x - pose[0], dy = y - pose[1];
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  double gx = 0.0, gy = 0.0;
  const double r = detail::templateFaceResidual(tpl, side, lx, ly, nullptr, &gx, &gy, g_hw);
  if (jp) {
    jp[0] = -c * gx + s * gy;
    jp[1] = -s * gx - c * gy;
    jp[2] = gx * ly - gy * lx;
  }
  return r;
}

// The template residual of one point: a parameter block for the pose, and with kWidth a second
// one for the half width (the size fit).
template <bool kWidth>
class TemplateCost final
    : public std::conditional_t<kWidth, ceres::SizedCostFunction<1, 3, 1>, ceres::SizedCostFunction<1, 3>> {
 public:
  TemplateCost(const DockTemplate* tpl, const std::array<double, 3>* side, double x, double y, SharedTrig* trig)
      : tpl_(tpl), side_(side), x_(x), y_(y), trig_(trig) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    if constexpr (kWidth) {
      double ghw = 0.0;
      r[0] = templatePointResidual(resized(*tpl_, p[1][0], tpl_->side_length), *side_, x_, y_, p[0], *trig_,
                                   J ? J[0] : nullptr, &ghw);
      if (J && J[1]) J[1][0] = ghw;
    } else {
      r[0] = templatePointResidual(*tpl_, *side_, x_, y_, p[0], *trig_, J ? J[0] : nullptr, nullptr);
    }
    return true;
  }

 private:
  const DockTemplate* tpl_;
  const std::array<double, 3>* side_;
  double x_, y_;
  SharedTrig* trig_;
};

/// The problems here own neither their costs (a deque on the stack) nor their loss.
ceres::Problem::Options borrowedCosts() {
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.disable_all_safety_checks = true;
  return po;
}

ceres::Solver::Options solverOptions(int max_iterations) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // 2-3 parameters: J^T J is tiny
  o.max_num_iterations = max_iterations;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.num_threads = 1;
  o.function_tolerance = 1e-8;
  o.parameter_tolerance = 1e-9;
  return o;
}

}  // namespace

Line2 refineLine(const std::vector<Vec2>& points, const Line2& initial, double loss_scale) {
  if (points.size() < 3) return initial;
  double line[2] = {initial.alpha, initial.d};
  ceres::Problem problem(borrowedCosts());
  ceres::HuberLoss loss(loss_scale);
  SharedTrig trig;
  std::deque<LineCost> costs;
  for (const Vec2& p : points) {
    costs.emplace_back(p.x(), p.y(), &trig);
    problem.AddResidualBlock(&costs.back(), &loss, line);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solverOptions(5), &problem, &summary);  // RANSAC starts it close
  if (!std::isfinite(line[0]) || !std::isfinite(line[1])) return initial;
  return Line2::normalised(line[0], line[1]);
}

TemplateFit fitDockTemplate(const DockTemplate& tpl, const std::vector<Vec2>& points, const Vec2& sensor,
                            const Pose2& initial, const TemplateFitConfig& cfg) {
  TemplateFit fit;
  fit.dock = initial;
  if (points.size() < 4) return fit;
  double pose[3] = {initial.x, initial.y, initial.psi};
  const auto side = detail::sensorSides(tpl, initial.toLocal(sensor));
  ceres::Problem problem(borrowedCosts());
  ceres::CauchyLoss loss(cfg.loss_scale);
  SharedTrig trig;
  std::deque<TemplateCost<false>> costs;
  for (const Vec2& p : points) {
    costs.emplace_back(&tpl, &side, p.x(), p.y(), &trig);
    problem.AddResidualBlock(&costs.back(), &loss, pose);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solverOptions(cfg.max_iterations), &problem, &summary);
  if (!std::isfinite(pose[0]) || !std::isfinite(pose[1]) || !std::isfinite(pose[2])) return fit;
  fit.dock = {pose[0], pose[1], wrapAngle(pose[2])};
  fit.iterations = static_cast<int>(summary.iterations.size());
  fit.converged = summary.termination_type == ceres::CONVERGENCE;

  // RMS of the residuals that are not outliers.
  double ss = 0.0;
  int m = 0;
  const double cut = 3.0 * cfg.loss_scale;
  for (const Vec2& p : points) {
    const double r = templateResidual(tpl, fit.dock.toLocal(p), fit.dock.toLocal(sensor));
    if (std::abs(r) < cut) {
      ss += r * r;
      ++m;
    }
  }
  fit.rms = m > 0 ? std::sqrt(ss / m) : 0.0;

  // Without a covariance (a direction the points leave free) the pose is trusted little.
  Eigen::Matrix3d cov = Eigen::Vector3d(1.0, 1.0, 0.1).asDiagonal();
  // ceres::Covariance logs an error on a rank-deficient problem (a view that leaves a direction
  // free): check the conditioning of J^T J first and keep the large default then.
  bool well_posed = false;
  {
    Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
    const double c = std::cos(pose[2]), s = std::sin(pose[2]);
    for (const Vec2& p : points) {
      const double dx = p.x() - pose[0], dy = p.y() - pose[1];
      const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
      double gx = 0.0, gy = 0.0;
      detail::templateFaceResidual(tpl, side, lx, ly, nullptr, &gx, &gy);
      const Eigen::Vector3d J(-c * gx + s * gy, -s * gx - c * gy, gx * ly - gy * lx);
      JtJ += J * J.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(JtJ, Eigen::EigenvaluesOnly);
    const double hi = es.eigenvalues().maxCoeff(), lo = es.eigenvalues().minCoeff();
    well_posed = hi > 0.0 && lo > 1e-8 * hi;
  }
  if (cfg.covariance && well_posed) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.num_threads = 1;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks{{pose, pose}};
    if (covariance.Compute(blocks, &problem)) {
      double c[9];
      covariance.GetCovarianceBlock(pose, pose, c);
      const double s2 = points.size() > 3 ? 2.0 * summary.final_cost / static_cast<double>(points.size() - 3) : 1.0;
      cov = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c) * s2;
    }
  }
  cov(0, 0) += cfg.min_sigma_xy * cfg.min_sigma_xy;
  cov(1, 1) += cfg.min_sigma_xy * cfg.min_sigma_xy;
  cov(2, 2) += cfg.min_sigma_theta * cfg.min_sigma_theta;
  fit.covariance = 0.5 * (cov + cov.transpose());
  return fit;
}

SizeFit fitDockSize(const DockTemplate& tpl, const std::vector<Vec2>& points, const Vec2& sensor, const Pose2& initial,
                    const TemplateFitConfig& cfg, const SizeBounds& bounds) {
  SizeFit out{tpl, initial, false};
  if (points.size() < 6) return out;
  double pose[3] = {initial.x, initial.y, initial.psi};
  double size[1] = {std::clamp(tpl.half_width, bounds.min_half_width, bounds.max_half_width)};
  const auto side = detail::sensorSides(resized(tpl, size[0], tpl.side_length), initial.toLocal(sensor));
  ceres::Problem problem(borrowedCosts());
  ceres::CauchyLoss loss(cfg.loss_scale);
  SharedTrig trig;
  std::deque<TemplateCost<true>> costs;
  for (const Vec2& p : points) {
    costs.emplace_back(&tpl, &side, p.x(), p.y(), &trig);
    problem.AddResidualBlock(&costs.back(), &loss, pose, size);
  }
  problem.SetParameterLowerBound(size, 0, bounds.min_half_width);
  problem.SetParameterUpperBound(size, 0, bounds.max_half_width);
  ceres::Solver::Options o = solverOptions(cfg.max_iterations);
  o.linear_solver_type = ceres::DENSE_QR;  // a direction the view leaves free makes J^T J singular
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  if (!std::isfinite(pose[0]) || !std::isfinite(pose[1]) || !std::isfinite(pose[2]) || !std::isfinite(size[0])) {
    return out;
  }
  out.tpl = resized(tpl, size[0], tpl.side_length);
  out.dock = {pose[0], pose[1], wrapAngle(pose[2])};
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  return out;
}

}  // namespace berth::perception
