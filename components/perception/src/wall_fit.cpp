// Line2 and the Gaussian mixture (EM in Eigen, seeded k-means++ initialisation).
#include "berth/perception/wall_fit.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace berth::perception {

Line2 Line2::normalised(double alpha, double d) {
  if (d < 0.0) {
    d = -d;
    alpha += std::numbers::pi;
  }
  return {wrapAngle(alpha), d};
}

Line2 Line2::throughPoint(const Vec2& p, const Vec2& u) {
  const double alpha = std::atan2(u.x(), -u.y());  // normal = u rotated by -90°
  const Vec2 n(std::cos(alpha), std::sin(alpha));
  return normalised(alpha, n.dot(p));
}

int GaussianMixture::classify(const Vec2& p) const {
  int best = 0;
  double best_v = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < size(); ++k) {
    const Eigen::Matrix2d& S = covariances[static_cast<std::size_t>(k)];
    const double det = S.determinant();
    const Vec2 d = p - means[static_cast<std::size_t>(k)];
    const double m = d.dot(S.inverse() * d);
    const double v = std::log(weights[static_cast<std::size_t>(k)]) - 0.5 * std::log(det) - 0.5 * m;
    if (v > best_v) {
      best_v = v;
      best = k;
    }
  }
  return best;
}

namespace {

// splitmix64: small, seeded, identical everywhere.
struct SplitMix {
  std::uint64_t s;
  double uniform() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
};

std::vector<Vec2> kMeansPlusPlus(const std::vector<Vec2>& pts, int k, std::uint64_t seed) {
  SplitMix rng{seed * 0x2545F4914F6CDD1Dull + 7};
  const std::size_t n = pts.size();
  std::vector<Vec2> centres;
  centres.push_back(pts[std::min(n - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(n)))]);
  std::vector<double> d2(n, std::numeric_limits<double>::infinity());
  while (static_cast<int>(centres.size()) < k) {
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      d2[i] = std::min(d2[i], (pts[i] - centres.back()).squaredNorm());
      total += d2[i];
    }
    if (total <= 0.0) throw std::invalid_argument("fitGmm: fewer distinct points than components");
    double u = rng.uniform() * total;
    std::size_t pick = n - 1;
    for (std::size_t i = 0; i < n; ++i) {
      u -= d2[i];
      if (u <= 0.0) {
        pick = i;
        break;
      }
    }
    centres.push_back(pts[pick]);
  }
  // A few Lloyd steps.
  std::vector<int> lab(n, 0);
  for (int it = 0; it < 5; ++it) {
    std::vector<Vec2> sum(static_cast<std::size_t>(k), Vec2::Zero());
    std::vector<int> cnt(static_cast<std::size_t>(k), 0);
    for (std::size_t i = 0; i < n; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int c = 0; c < k; ++c) {
        const double d = (pts[i] - centres[static_cast<std::size_t>(c)]).squaredNorm();
        if (d < best) {
          best = d;
          lab[i] = c;
        }
      }
      sum[static_cast<std::size_t>(lab[i])] += pts[i];
      ++cnt[static_cast<std::size_t>(lab[i])];
    }
    for (int c = 0; c < k; ++c) {
      if (cnt[static_cast<std::size_t>(c)] > 0) centres[static_cast<std::size_t>(c)] = sum[static_cast<std::size_t>(c)] / cnt[static_cast<std::size_t>(c)];
    }
  }
  return centres;
}

/// Covariances and weights of `g` (means set) from the hard k-means assignment of `pts`.
void initialCovariances(const std::vector<Vec2>& pts, int k, const GmmConfig& cfg, GaussianMixture& g) {
  const int n = static_cast<int>(pts.size());
  std::vector<Eigen::Matrix2d> S(static_cast<std::size_t>(k), Eigen::Matrix2d::Zero());
  std::vector<int> cnt(static_cast<std::size_t>(k), 0);
  for (const Vec2& p : pts) {
    int best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (int c = 0; c < k; ++c) {
      const double d = (p - g.means[static_cast<std::size_t>(c)]).squaredNorm();
      if (d < bd) {
        bd = d;
        best = c;
      }
    }
    const Vec2 d = p - g.means[static_cast<std::size_t>(best)];
    S[static_cast<std::size_t>(best)] += d * d.transpose();
    ++cnt[static_cast<std::size_t>(best)];
  }
  for (int c = 0; c < k; ++c) {
    const auto ci = static_cast<std::size_t>(c);
    g.covariances.push_back(S[ci] / std::max(1, cnt[ci]) + cfg.reg_covar * Eigen::Matrix2d::Identity());
    g.weights[ci] = std::max(1, cnt[ci]) / static_cast<double>(n);
  }
}

/// The values made opaque to the optimiser, unchanged: products so marked are not fused into the
/// additions that follow (floating-point contraction), so they are rounded as before.
inline void keepRounded(double& a, double& b, double& c, double& d) {
#if defined(__GNUC__) && defined(__x86_64__)
  asm volatile("" : "+x"(a), "+x"(b), "+x"(c), "+x"(d));
#elif defined(__GNUC__) && defined(__aarch64__)
  asm volatile("" : "+w"(a), "+w"(b), "+w"(c), "+w"(d));
#elif defined(__GNUC__)
  asm volatile("" : "+m"(a), "+m"(b), "+m"(c), "+m"(d));
#endif
}

/// E step (log-sum-exp per point): responsibilities into `resp`; returns the log-likelihood.
double expectation(const std::vector<Vec2>& pts, const GaussianMixture& g, Eigen::MatrixXd& resp) {
  const int n = static_cast<int>(pts.size()), k = g.size();
  const double log2pi = std::log(2.0 * std::numbers::pi);
  std::vector<Eigen::Matrix2d> inv(static_cast<std::size_t>(k));
  std::vector<double> lognorm(static_cast<std::size_t>(k));
  for (int c = 0; c < k; ++c) {
    const auto ci = static_cast<std::size_t>(c);
    inv[ci] = g.covariances[ci].inverse();
    lognorm[ci] = std::log(g.weights[ci]) - log2pi - 0.5 * std::log(g.covariances[ci].determinant());
  }
  double ll = 0.0;
  for (int i = 0; i < n; ++i) {
    double mx = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < k; ++c) {
      const auto ci = static_cast<std::size_t>(c);
      const Vec2 d = pts[static_cast<std::size_t>(i)] - g.means[ci];
      resp(i, c) = lognorm[ci] - 0.5 * d.dot(inv[ci] * d);
      mx = std::max(mx, resp(i, c));
    }
    // exp(r_c - lse) = exp(r_c - mx) / s: one exponential per component.
    double s = 0.0;
    for (int c = 0; c < k; ++c) s += resp(i, c) = std::exp(resp(i, c) - mx);
    ll += mx + std::log(s);
    for (int c = 0; c < k; ++c) resp(i, c) /= s;
  }
  return ll;
}

/// M step: weights, means and covariances of `g` from the responsibilities.
void maximisation(const std::vector<Vec2>& pts, const Eigen::MatrixXd& resp, const GmmConfig& cfg,
                  GaussianMixture& g) {
  const int n = static_cast<int>(pts.size());
  for (int c = 0; c < g.size(); ++c) {
    const auto ci = static_cast<std::size_t>(c);
    double nk = 1e-12;
    for (int i = 0; i < n; ++i) nk += resp(i, c);
    Vec2 mean = Vec2::Zero();
    for (int i = 0; i < n; ++i) mean += resp(i, c) * pts[static_cast<std::size_t>(i)];
    mean /= nk;
    // S = sum r d d^T, each product rounded before it is added (as Eigen's outer-product
    // temporary was), the sums in registers: the temporary's store and a wider load of it stalled.
    double s00 = 0.0, s01 = 0.0, s10 = 0.0, s11 = 0.0;
    for (int i = 0; i < n; ++i) {
      const Vec2 d = pts[static_cast<std::size_t>(i)] - mean;
      const double a0 = resp(i, c) * d.x(), a1 = resp(i, c) * d.y();
      double p00 = a0 * d.x(), p10 = a1 * d.x(), p01 = a0 * d.y(), p11 = a1 * d.y();
      keepRounded(p00, p10, p01, p11);
      s00 += p00;
      s10 += p10;
      s01 += p01;
      s11 += p11;
    }
    Eigen::Matrix2d S;
    S << s00, s01, s10, s11;
    g.means[ci] = mean;
    g.covariances[ci] = S / nk + cfg.reg_covar * Eigen::Matrix2d::Identity();
    g.weights[ci] = std::max(nk / n, 1e-9);
  }
}

}  // namespace

GaussianMixture fitGmm(const std::vector<Vec2>& pts, int k, const GmmConfig& cfg) {
  if (k < 1) throw std::invalid_argument("fitGmm: k must be >= 1");
  if (static_cast<int>(pts.size()) < k) throw std::invalid_argument("fitGmm: fewer points than components");
  const int n = static_cast<int>(pts.size());
  GaussianMixture g;
  g.means = kMeansPlusPlus(pts, k, cfg.seed);
  g.weights.assign(static_cast<std::size_t>(k), 1.0 / k);
  initialCovariances(pts, k, cfg, g);
  Eigen::MatrixXd resp(n, k);
  double prev = -std::numeric_limits<double>::infinity();
  for (int it = 0; it < cfg.max_iterations; ++it) {
    const double ll = expectation(pts, g, resp);
    g.log_likelihood = ll;
    g.iterations = it + 1;
    if (ll - prev < cfg.tolerance * n) break;
    prev = ll;
    maximisation(pts, resp, cfg, g);
  }
  const int params = 6 * k - 1;  // 2 mean + 3 covariance per component, k - 1 weights
  g.bic = -2.0 * g.log_likelihood + params * std::log(static_cast<double>(n));
  return g;
}

GaussianMixture fitGmmBic(const std::vector<Vec2>& pts, int k_min, int k_max, const GmmConfig& cfg) {
  GaussianMixture best;
  bool have = false;
  for (int k = k_min; k <= k_max; ++k) {
    if (static_cast<int>(pts.size()) < 2 * k) break;
    GaussianMixture g;
    try {
      g = fitGmm(pts, k, cfg);
    } catch (const std::invalid_argument&) {
      break;
    }
    if (!have || g.bic < best.bic) {
      best = std::move(g);
      have = true;
    }
  }
  if (!have) throw std::invalid_argument("fitGmmBic: too few points");
  return best;
}

}  // namespace berth::perception
