// The one translation unit that includes Ceres: robust line refinement (5a) and the template
// pose fit with covariance (5b).
#include "berth/perception/dock_model.hpp"
#include "berth/perception/wall_fit.hpp"

#include "template_residual.hpp"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace berth::perception {
namespace {

// Analytic costs, all points in one residual block. A robust loss on a block applies to the
// block's squared norm, so each point's residual is made robust here instead: r -> sign(r)
// sqrt(rho(r^2)), whose square is the point's robust cost. The total cost is the same as with a
// block and a loss per point, at one block's bookkeeping in Ceres (per-point blocks cost most of
// the fits' time there: Ceres' evaluation loop, validity checks and the loss per block).
struct Robust {
  enum class Kind { cauchy, huber } kind;
  double b;  ///< scale^2
  /// The robust residual of r and its derivative d/dr.
  void apply(double r, double& out, double& d) const {
    const double sq = r * r;
    double rho, rho1;
    if (kind == Kind::cauchy) {
      rho = b * std::log1p(sq / b);
      rho1 = 1.0 / (1.0 + sq / b);
    } else if (sq <= b) {
      rho = sq, rho1 = 1.0;
    } else {
      const double root = std::sqrt(sq);
      rho = 2.0 * std::sqrt(b) * root - b;
      rho1 = std::sqrt(b) / root;
    }
    const double rt = std::sqrt(rho);
    out = r < 0.0 ? -rt : rt;
    d = rt > 1e-150 ? rho1 * std::abs(r) / rt : 1.0;  // -> rho'(0) = 1 as r -> 0
  }
  /// The weight of a point's J^T J with this loss as Ceres' Corrector has it (the row scaled by
  /// sqrt(rho'), for a loss with rho'' <= 0 like Cauchy and Huber): rho', for the covariance.
  double jacobianWeight(double r) const {
    const double sq = r * r;
    if (kind == Kind::cauchy) return 1.0 / (1.0 + sq / b);
    return sq <= b ? 1.0 : std::sqrt(b / sq);
  }
};

class LineCost final : public ceres::CostFunction {
 public:
  LineCost(const std::vector<Vec2>& pts, Robust loss) : pts_(pts), loss_(loss) {
    set_num_residuals(static_cast<int>(pts.size()));
    mutable_parameter_block_sizes()->push_back(2);
  }
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const double c = std::cos(p[0][0]), s = std::sin(p[0][0]);
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      const double x = pts_[i].x(), y = pts_[i].y();
      double d = 0.0;
      loss_.apply(c * x + s * y - p[0][1], r[i], d);
      if (J && J[0]) {
        J[0][2 * i] = d * (-s * x + c * y);
        J[0][2 * i + 1] = -d;
      }
    }
    return true;
  }

 private:
  const std::vector<Vec2>& pts_;
  Robust loss_;
};

// The residual of the point (x, y) in the dock frame of a dock at `pose` (x, y, theta, with its
// cosine c and sine s), its gradient with respect to the pose into jp[3] when given, and with
// respect to the half width into g_hw.
double templatePointResidual(const DockTemplate& tpl, const std::array<double, 3>& side, double x, double y,
                             const double* pose, double c, double s, double* jp, double* g_hw) {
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

// Every point's template residual, robust: a parameter block for the pose, and with `width` a
// second one for the half width (the size fit).
class TemplateCost final : public ceres::CostFunction {
 public:
  TemplateCost(const DockTemplate& tpl, const std::array<double, 3>& side, const std::vector<Vec2>& pts, Robust loss,
               bool width)
      : tpl_(tpl), side_(side), pts_(pts), loss_(loss), width_(width) {
    set_num_residuals(static_cast<int>(pts.size()));
    mutable_parameter_block_sizes()->push_back(3);
    if (width) mutable_parameter_block_sizes()->push_back(1);
  }
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const DockTemplate tpl = width_ ? resized(tpl_, p[1][0], tpl_.side_length) : tpl_;
    const double c = std::cos(p[0][2]), s = std::sin(p[0][2]);
    double jp[3], ghw = 0.0;
    const bool want = J && J[0];
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      const double ri = templatePointResidual(tpl, side_, pts_[i].x(), pts_[i].y(), p[0], c, s, want ? jp : nullptr,
                                              width_ ? &ghw : nullptr);
      double d = 0.0;
      loss_.apply(ri, r[i], d);
      if (want) {
        for (int k = 0; k < 3; ++k) J[0][3 * i + static_cast<std::size_t>(k)] = d * jp[k];
      }
      if (width_ && J && J[1]) J[1][i] = d * ghw;
    }
    return true;
  }

 private:
  const DockTemplate& tpl_;
  const std::array<double, 3>& side_;
  const std::vector<Vec2>& pts_;
  Robust loss_;
  bool width_;
};

/// The problems here do not own their costs (on the stack).
ceres::Problem::Options borrowedCosts() {
  ceres::Problem::Options po;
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
  o.function_tolerance = 1e-6;
  o.parameter_tolerance = 1e-6;
  return o;
}

}  // namespace

Line2 refineLine(const std::vector<Vec2>& points, const Line2& initial, double loss_scale) {
  if (points.size() < 3) return initial;
  double line[2] = {initial.alpha, initial.d};
  ceres::Problem problem(borrowedCosts());
  LineCost cost(points, {Robust::Kind::huber, loss_scale * loss_scale});
  problem.AddResidualBlock(&cost, nullptr, line);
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
  const Robust loss{Robust::Kind::cauchy, cfg.loss_scale * cfg.loss_scale};
  TemplateCost cost(tpl, side, points, loss, false);
  problem.AddResidualBlock(&cost, nullptr, pose);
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

  // Without a covariance (a direction the points leave free) the pose is trusted little. With
  // one: (J^T W J)^-1 scaled by the residual variance, J the points' residual gradients and W
  // the loss's weights (Robust::jacobianWeight), as ceres::Covariance gives it; a
  // rank-deficient J^T J (a view that leaves a direction free) keeps the large default.
  Eigen::Matrix3d cov = Eigen::Vector3d(1.0, 1.0, 0.1).asDiagonal();
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero(), JtWJ = Eigen::Matrix3d::Zero();
  {
    const double c = std::cos(pose[2]), s = std::sin(pose[2]);
    double jp[3];
    for (const Vec2& p : points) {
      const double r = templatePointResidual(tpl, side, p.x(), p.y(), pose, c, s, jp, nullptr);
      const Eigen::Vector3d J(jp[0], jp[1], jp[2]);
      JtJ += J * J.transpose();
      JtWJ += loss.jacobianWeight(r) * J * J.transpose();
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(JtJ, Eigen::EigenvaluesOnly);
  const double hi = es.eigenvalues().maxCoeff(), lo = es.eigenvalues().minCoeff();
  const bool well_posed = hi > 0.0 && lo > 1e-8 * hi;
  if (cfg.covariance && well_posed) {
    const double s2 = points.size() > 3 ? 2.0 * summary.final_cost / static_cast<double>(points.size() - 3) : 1.0;
    cov = JtWJ.inverse() * s2;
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
  TemplateCost cost(tpl, side, points, {Robust::Kind::cauchy, cfg.loss_scale * cfg.loss_scale}, true);
  problem.AddResidualBlock(&cost, nullptr, pose, size);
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
