#include "berth/perception/detector.hpp"

#include "template_residual.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace berth::perception {
namespace {

constexpr double kPi = std::numbers::pi;

Vec2 rot90(const Vec2& v) { return {-v.y(), v.x()}; }

/// A wall found in the points: its line, the extent of its inliers along it, their number.
struct FoundWall {
  Line2 line;
  Vec2 a, b;
  int count = 0;
  double length() const { return (b - a).norm(); }
  Vec2 mid() const { return 0.5 * (a + b); }
};

/// Hypothesis score: support minus free-space violations, with per-wall statistics.
struct Score {
  double value = -std::numeric_limits<double>::infinity();
  int inliers = 0;
  int violations = 0;
  int predicted = 0;
  std::array<int, 3> wall_points{0, 0, 0};
  std::array<double, 3> wall_extent{0, 0, 0};
  // Expected visibility from ray-casting the template at this pose (rays occluded by something
  // nearer excluded): returns each wall should give, the length they span, and how many of those
  // rays meet the wall at a non-grazing angle.
  std::array<int, 3> expected_points{0, 0, 0};
  std::array<double, 3> expected_extent{0, 0, 0};
  std::array<int, 3> expected_strong{0, 0, 0};
};

/// Takes at most `max` elements of `v`, evenly strided (deterministic).
void strided(const std::vector<Vec2>& v, int max, std::vector<Vec2>& out) {
  out.clear();
  if (static_cast<int>(v.size()) <= max) {
    out = v;
    return;
  }
  const double step = static_cast<double>(v.size()) / max;
  for (int i = 0; i < max; ++i) out.push_back(v[static_cast<std::size_t>(i * step)]);
}

}  // namespace

struct DockDetector::Work {
  ScanPoints points;
  std::vector<Vec2> group, sub, comp, inl, fitpts, tmp;
  std::vector<double> proj, weight;
  // Ray directions in the vessel frame, cached for the scan geometry they were made for.
  std::vector<Vec2> ray_dir;
  double ray_key[3] = {0.0, 0.0, -1.0};
};

DockDetector::DockDetector(DetectorConfig config) : config_(std::move(config)), work_(std::make_unique<Work>()) {}
DockDetector::~DockDetector() = default;
DockDetector::DockDetector(DockDetector&&) noexcept = default;
DockDetector& DockDetector::operator=(DockDetector&&) noexcept = default;
const ScanPoints& DockDetector::lastPoints() const { return work_->points; }

std::array<DockWall, 3> dockWalls(const DockTemplate& tpl, const Pose2& dock, const Pose2& vessel,
                                  const Footprint& footprint, double* min_clearance) {
  std::array<DockWall, 3> out{};
  const auto segs = tpl.walls(dock);
  const auto corners = footprint.corners(vessel);
  double mc = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    DockWall& w = out[static_cast<std::size_t>(k)];
    w.role = static_cast<WallRole>(k);
    w.segment = segs[static_cast<std::size_t>(k)];
    double c = std::numeric_limits<double>::infinity();
    for (const Vec2& p : corners) c = std::min(c, w.segment.distanceTo(p));
    w.clearance = std::max(0.0, c - 0.5 * tpl.wall_thickness);
    mc = std::min(mc, w.clearance);
  }
  if (min_clearance) *min_clearance = mc;
  return out;
}

DockMeasurement DockDetector::detect(const ScanView& scan, const Pose2& vessel) {
  const auto t0 = std::chrono::steady_clock::now();
  const DetectorConfig& cfg = config_;
  const DockTemplate& tpl = cfg.dock;
  Work& w = *work_;
  DockMeasurement m;
  auto finish = [&]() {
    m.processing_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return m;
  };

  if (scanGeometryProblem(scan)) return finish();  // the node reports what is wrong
  if (!vessel.finite()) return finish();
  scanToPoints(scan, cfg.mount, cfg.max_range, w.points);
  const auto& P = w.points.xy;
  m.scan_points = static_cast<int>(P.size());
  if (static_cast<int>(P.size()) < std::max(cfg.dbscan.min_points, 2 * cfg.min_wall_points)) return finish();
  const Vec2 sensor = cfg.mount.position();

  // --- Stage 2: clusters and dock-sized candidate groups.
  const Clustering cl = dbscan(P, cfg.dbscan);
  m.clusters = cl.num_clusters;
  struct Box {
    Vec2 lo, hi;
    int count = 0;
    double diag() const { return (hi - lo).norm(); }
    double gap(const Box& o) const {
      const Vec2 d = (o.lo - hi).cwiseMax(lo - o.hi).cwiseMax(Vec2::Zero());
      return d.norm();
    }
  };
  std::vector<Box> boxes(static_cast<std::size_t>(cl.num_clusters),
                         Box{Vec2::Constant(1e18), Vec2::Constant(-1e18), 0});
  for (std::size_t i = 0; i < P.size(); ++i) {
    const int l = cl.labels[i];
    if (l < 0) continue;
    Box& b = boxes[static_cast<std::size_t>(l)];
    b.lo = b.lo.cwiseMin(P[i]);
    b.hi = b.hi.cwiseMax(P[i]);
    ++b.count;
  }
  std::vector<int> cand;
  for (int c = 0; c < cl.num_clusters; ++c) {
    const Box& b = boxes[static_cast<std::size_t>(c)];
    if (b.count >= cfg.min_cluster_points && b.diag() <= cfg.max_dock_extent) cand.push_back(c);
  }
  // Groups: each candidate alone, plus candidates merged greedily across small gaps.
  std::vector<std::vector<int>> groups;
  for (int c : cand) groups.push_back({c});
  {
    std::vector<char> used(cand.size(), 0);
    for (std::size_t i = 0; i < cand.size(); ++i) {
      if (used[i]) continue;
      std::vector<int> g{cand[i]};
      Box gb = boxes[static_cast<std::size_t>(cand[i])];
      for (std::size_t j = i + 1; j < cand.size(); ++j) {
        if (used[j]) continue;
        const Box& b = boxes[static_cast<std::size_t>(cand[j])];
        Box u{gb.lo.cwiseMin(b.lo), gb.hi.cwiseMax(b.hi), gb.count + b.count};
        if (gb.gap(b) <= cfg.merge_gap && u.diag() <= cfg.max_dock_extent) {
          g.push_back(cand[j]);
          gb = u;
          used[j] = 1;
        }
      }
      if (g.size() > 1) groups.push_back(std::move(g));
    }
  }

  // --- Stages 3-5a per group: walls; then pose hypotheses.
  std::vector<Pose2> hyps;
  auto addHyp = [&](const Vec2& c, const Vec2& dir) { hyps.push_back({c.x(), c.y(), std::atan2(dir.y(), dir.x())}); };
  const double cos_par = std::cos(cfg.parallel_tolerance), sin_perp = std::sin(cfg.parallel_tolerance);
  for (const auto& g : groups) {
    w.group.clear();
    for (std::size_t i = 0; i < P.size(); ++i) {
      if (std::find(g.begin(), g.end(), cl.labels[i]) != g.end()) w.group.push_back(P[i]);
    }
    if (static_cast<int>(w.group.size()) < 2 * cfg.min_wall_points) continue;
    {  // A straight thin group longer than any dock wall (a quay) cannot be the dock: skip the fits.
      Vec2 mean = Vec2::Zero();
      for (const Vec2& p : w.group) mean += p;
      mean /= static_cast<double>(w.group.size());
      Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
      for (const Vec2& p : w.group) C += (p - mean) * (p - mean).transpose();
      C /= static_cast<double>(w.group.size());
      const double half_tr = 0.5 * (C(0, 0) + C(1, 1));
      const double disc = std::hypot(0.5 * (C(0, 0) - C(1, 1)), C(0, 1));
      const double minor = std::sqrt(std::max(0.0, half_tr - disc));
      const double major = std::sqrt(std::max(0.0, half_tr + disc));
      // A uniform segment of length l has a standard deviation l / sqrt(12) along it.
      if (minor < 0.2 && major * std::sqrt(12.0) > tpl.side_length + 1.0) continue;
    }
    strided(w.group, cfg.gmm_max_points, w.sub);
    GaussianMixture gmm;
    try {
      gmm = fitGmmBic(w.sub, 2, 3, cfg.gmm);
    } catch (const std::invalid_argument&) {
      continue;
    }
    std::vector<int> lab(w.sub.size());
    for (std::size_t i = 0; i < w.sub.size(); ++i) lab[i] = gmm.classify(w.sub[i]);
    // A line's inliers in the whole group (into w.inl) and the longest run of them without a gap
    // over 1 m along it.
    auto measure = [&](const Line2& line) {
      w.inl.clear();
      for (const Vec2& p : w.group) {
        if (std::abs(line.signedDistance(p)) < cfg.ransac.threshold) w.inl.push_back(p);
      }
      FoundWall fw{line, Vec2::Zero(), Vec2::Zero(), 0};
      if (static_cast<int>(w.inl.size()) < cfg.min_wall_points) return fw;
      const Vec2 u = line.direction();
      w.proj.clear();
      for (const Vec2& p : w.inl) w.proj.push_back(u.dot(p));
      std::sort(w.proj.begin(), w.proj.end());
      std::size_t bs = 0, be = 0, s = 0;
      for (std::size_t i = 1; i <= w.proj.size(); ++i) {
        if (i == w.proj.size() || w.proj[i] - w.proj[i - 1] > 1.0) {
          if (i - s > be - bs) {
            bs = s;
            be = i;
          }
          s = i;
        }
      }
      const Vec2 foot = line.d * line.normal();
      fw.a = foot + w.proj[bs] * u;
      fw.b = foot + w.proj[be - 1] * u;
      fw.count = static_cast<int>(be - bs);
      return fw;
    };
    std::vector<FoundWall> walls;
    for (int k = 0; k < gmm.size(); ++k) {
      w.comp.clear();
      for (std::size_t i = 0; i < w.sub.size(); ++i) {
        if (lab[i] == k) w.comp.push_back(w.sub[i]);
      }
      if (w.comp.size() < 6) continue;
      RansacConfig rc = cfg.ransac;
      rc.seed = cfg.seed * 31 + static_cast<std::uint64_t>(k);
      const auto lf = ransacLine(w.comp, rc);
      if (!lf) continue;
      const FoundWall fw = measure(lf->line);
      if (fw.count >= cfg.min_wall_points) walls.push_back(fw);
    }
    // Drop duplicates (two components on one wall, or a line across another's noise): a wall
    // must keep enough inliers that no stronger wall already explains.
    std::sort(walls.begin(), walls.end(), [](const FoundWall& a, const FoundWall& b) { return a.count > b.count; });
    std::vector<FoundWall> uniq;
    for (const FoundWall& fw : walls) {
      int own = 0;
      for (const Vec2& p : w.group) {
        if (std::abs(fw.line.signedDistance(p)) >= cfg.ransac.threshold) continue;
        bool taken = false;
        for (const FoundWall& u : uniq) taken = taken || std::abs(u.line.signedDistance(p)) < cfg.ransac.threshold;
        own += !taken;
      }
      if (own >= std::max(cfg.min_wall_points, fw.count / 2)) uniq.push_back(fw);
    }
    // Stage 5a on the distinct walls only: Huber refinement on the inliers, then re-measured.
    for (FoundWall& fw : uniq) {
      measure(fw.line);
      strided(w.inl, cfg.line_max_points, w.tmp);
      const Line2 line = refineLine(w.tmp, fw.line, cfg.line_loss_scale);
      const FoundWall rf = measure(line);
      if (rf.count >= cfg.min_wall_points) fw = rf;
    }
    for (const FoundWall& fw : uniq) m.observed_walls.push_back({vessel.toParent(fw.a), vessel.toParent(fw.b)});
    const std::size_t hyps_before = hyps.size();

    const double L = tpl.side_length, W = 2.0 * tpl.half_width, b = tpl.back_offset;
    for (std::size_t i = 0; i < uniq.size(); ++i) {
      for (std::size_t j = i + 1; j < uniq.size(); ++j) {
        const FoundWall &wi = uniq[i], &wj = uniq[j];
        const Vec2 ui = wi.line.direction();
        Vec2 uj = wj.line.direction();
        const double cs = ui.dot(uj);
        if (std::abs(cs) > cos_par) {  // parallel: the two side walls?
          if (cs < 0) uj = -uj;
          const double sep = 0.5 * (std::abs(wi.line.signedDistance(wj.mid())) + std::abs(wj.line.signedDistance(wi.mid())));
          if (std::abs(sep - W) > cfg.width_tolerance) continue;
          const Vec2 u = (ui + uj).normalized();
          const double lo = std::min({u.dot(wi.a), u.dot(wi.b), u.dot(wj.a), u.dot(wj.b)});
          const double hi = std::max({u.dot(wi.a), u.dot(wi.b), u.dot(wj.a), u.dot(wj.b)});
          const Vec2 n = rot90(u);
          const double lat = 0.5 * (n.dot(wi.mid()) + n.dot(wj.mid()));
          const Vec2 c = 0.5 * (lo + hi) * u + lat * n;
          addHyp(c, u);
          addHyp(c, -u);
        } else if (std::abs(cs) < sin_perp) {  // perpendicular: a back wall and a side wall
          const Vec2 ni = wi.line.normal(), nj = wj.line.normal();
          Eigen::Matrix2d A;
          A << ni.transpose(), nj.transpose();
          const Vec2 corner = A.inverse() * Vec2(wi.line.d, wj.line.d);
          for (int swap = 0; swap < 2; ++swap) {
            const FoundWall& back = swap ? wj : wi;
            const FoundWall& side = swap ? wi : wj;
            if (back.length() > W + tpl.wall_thickness + 0.6 || side.length() > L + 0.6) continue;
            Vec2 us = side.line.direction();
            if (us.dot(side.mid() - corner) < 0) us = -us;
            Vec2 ub = back.line.direction();
            if (ub.dot(back.mid() - corner) < 0) ub = -ub;
            const Vec2 dir = -us;
            const Vec2 left = rot90(dir);
            const double s = ub.dot(left) > 0 ? -1.0 : 1.0;
            addHyp(corner - b * dir - s * tpl.half_width * left, dir);
          }
        }
      }
    }
    // No usable pair: every role each wall could play (the scoring and the fit decide).
    for (std::size_t i = 0; hyps.size() == hyps_before && i < uniq.size(); ++i) {
      const FoundWall& f = uniq[i];
      const Vec2 u = f.line.direction(), n = f.line.normal();
      if (f.length() <= W + tpl.wall_thickness + 0.6) {
        addHyp(f.mid() - b * n, n);
        addHyp(f.mid() + b * n, -n);
      }
      if (f.length() <= L + 0.6) {
        for (double sd : {1.0, -1.0}) {
          for (double sl : {1.0, -1.0}) {
            const Vec2 dir = sd * u;
            addHyp(f.mid() - sl * tpl.half_width * rot90(dir), dir);
          }
        }
      }
      if (i + 1 == uniq.size()) break;
    }
  }
  // Deduplicate.
  {
    std::vector<Pose2> uniq;
    for (const Pose2& h : hyps) {
      bool dup = false;
      for (const Pose2& u : uniq) {
        if ((h.position() - u.position()).norm() < 0.3 && std::abs(wrapAngle(h.psi - u.psi)) < degToRad(10.0)) dup = true;
      }
      if (!dup) uniq.push_back(h);
    }
    hyps.swap(uniq);
  }
  m.hypotheses = static_cast<int>(hyps.size());
  if (hyps.empty()) return finish();

  // --- Scoring on all scan points plus free space along the rays.
  const double R = tpl.radius();
  const double ray0 = cfg.mount.psi + scan.angle_min;
  const double inc = scan.angle_increment;
  const long full = std::abs(inc) > 0 ? std::lround(2.0 * kPi / std::abs(inc)) : 0;
  const bool is360 = full > 0 && static_cast<long>(scan.count) >= full;
  if (w.ray_key[0] != ray0 || w.ray_key[1] != inc || w.ray_key[2] != static_cast<double>(scan.count)) {
    w.ray_dir.resize(scan.count);
    for (std::size_t i = 0; i < scan.count; ++i) {
      const double th = ray0 + static_cast<double>(i) * inc;
      w.ray_dir[i] = {std::cos(th), std::sin(th)};
    }
    w.ray_key[0] = ray0;
    w.ray_key[1] = inc;
    w.ray_key[2] = static_cast<double>(scan.count);
  }
  const double r_cap = std::min(cfg.max_range, std::isnan(scan.range_max) ? cfg.max_range : scan.range_max);
  // Each point and each ray counts by the length of wall it covers (range x angle step), so a
  // near object with many points does not outweigh the dock further away.
  const double dtheta = std::abs(inc) > 0 ? std::abs(inc) : 1e-3;
  std::vector<double>& wt = w.weight;
  wt.resize(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) wt[i] = (P[i] - sensor).norm() * dtheta;
  const double misfit_band = 4.0 * cfg.inlier_threshold;
  // `grazing`: also count rays that meet a wall at a grazing angle and return nothing at all (or
  // from far beyond), which is only sound for a refined (cm-accurate) pose.
  auto score = [&](const Pose2& h, std::vector<Vec2>* gather, double gate, bool grazing) {
    Score sc;
    const Vec2 c = h.position();
    const double ch = std::cos(h.psi), sh = std::sin(h.psi);
    const Vec2 sensor_d = h.toLocal(sensor);
    const auto side = detail::sensorSides(tpl, sensor_d);
    std::array<double, 3> lo{1e18, 1e18, 1e18}, hi{-1e18, -1e18, -1e18};
    const double band = std::max(gate, misfit_band);
    const double reach2 = (R + band) * (R + band);
    double support = 0.0, misfit = 0.0, violated = 0.0;
    // Only the rays that can reach the template's neighbourhood (points are in ray order).
    std::array<std::pair<std::size_t, std::size_t>, 2> spans{{{0, P.size()}, {0, 0}}};
    {
      const Vec2 to_c = c - sensor;
      const double dist = to_c.norm();
      if (std::abs(inc) > 0 && dist > R + band + 0.1) {
        const double half = std::asin(std::min(1.0, (R + band) / dist));
        const double ac = std::atan2(to_c.y(), to_c.x());
        long k0 = static_cast<long>(std::floor((ac - half - ray0) / inc));
        long k1 = static_cast<long>(std::ceil((ac + half - ray0) / inc));
        if (k1 < k0) std::swap(k0, k1);
        const long n = static_cast<long>(scan.count);
        auto pointsOf = [&](long r0, long r1) {  // rays [r0, r1] -> points [i0, i1)
          const auto& ray = w.points.ray;
          const auto i0 = std::lower_bound(ray.begin(), ray.end(), static_cast<std::uint32_t>(std::max(0L, r0)));
          const auto i1 = std::upper_bound(ray.begin(), ray.end(), static_cast<std::uint32_t>(std::max(0L, r1)));
          return std::pair<std::size_t, std::size_t>(static_cast<std::size_t>(i0 - ray.begin()),
                                                     static_cast<std::size_t>(std::max(i0, i1) - ray.begin()));
        };
        if (k1 - k0 < n) {
          if (is360) {
            const long a0 = ((k0 % full) + full) % full, a1 = a0 + (k1 - k0);
            spans[0] = pointsOf(a0, std::min(a1, n - 1));
            if (a1 >= full) spans[1] = pointsOf(0, a1 - full);
          } else if (k1 >= 0 && k0 < n) {
            spans[0] = pointsOf(std::max(0L, k0), std::min(k1, n - 1));
          } else {
            spans[0] = {0, 0};
          }
        }
      }
    }
    for (const auto& [i_begin, i_end] : spans)
    for (std::size_t i = i_begin; i < i_end; ++i) {
      const Vec2 dp = P[i] - c;
      if (dp.squaredNorm() > reach2) continue;
      const double qx = ch * dp.x() + sh * dp.y(), qy = -sh * dp.x() + ch * dp.y();
      int k = 0;
      const double r = std::abs(detail::templateFaceResidual(tpl, side, qx, qy, &k));
      if (gather && r < gate) gather->push_back(P[i]);
      if (r < cfg.inlier_threshold) {
        ++sc.inliers;
        support += wt[i];
        const auto ki = static_cast<std::size_t>(k);
        ++sc.wall_points[ki];
        const double along = k == 2 ? qy : qx;
        lo[ki] = std::min(lo[ki], along);
        hi[ki] = std::max(hi[ki], along);
      } else if (r < misfit_band) {
        misfit += wt[i];
      }
    }
    for (int k = 0; k < 3; ++k) {
      sc.wall_extent[static_cast<std::size_t>(k)] = std::max(0.0, hi[static_cast<std::size_t>(k)] - lo[static_cast<std::size_t>(k)]);
    }
    // Free space: rays that should hit the template but return from well beyond it (not needed
    // when only gathering the points of a fit).
    if (std::abs(inc) > 0 && !gather) {
      // The faces the sensor sees (t/2 off the centre lines): at a grazing angle the difference
      // is metres of range.
      std::array<Segment, 3> segs;
      {
        const double ht = 0.5 * tpl.wall_thickness, hl = 0.5 * tpl.side_length, hb = tpl.half_width + ht;
        const double yl = tpl.half_width + side[0] * ht, yr = -tpl.half_width + side[1] * ht, xb = tpl.back_offset + side[2] * ht;
        segs[0] = {h.toParent({-hl, yl}), h.toParent({hl, yl})};
        segs[1] = {h.toParent({-hl, yr}), h.toParent({hl, yr})};
        segs[2] = {h.toParent({xb, -hb}), h.toParent({xb, hb})};
      }
      std::array<Vec2, 3> seg_dir;
      for (std::size_t sk = 0; sk < 3; ++sk) seg_dir[sk] = (segs[sk].b - segs[sk].a).normalized();
      std::array<double, 3> elo{1e18, 1e18, 1e18}, ehi{-1e18, -1e18, -1e18};
      const Vec2 to_c = c - sensor;
      const double dist = to_c.norm();
      double a_lo = 0.0, a_hi = 2.0 * kPi;
      if (dist > R + 0.1) {
        const double half = std::asin(std::min(1.0, R / dist));
        const double ac = std::atan2(to_c.y(), to_c.x());
        a_lo = ac - half;
        a_hi = ac + half;
      }
      long k0 = static_cast<long>(std::ceil((a_lo - ray0) / inc));
      long k1 = static_cast<long>(std::floor((a_hi - ray0) / inc));
      if (k1 < k0) std::swap(k0, k1);
      if (k1 - k0 > static_cast<long>(scan.count)) k1 = k0 + static_cast<long>(scan.count);
      for (long k = k0; k <= k1; ++k) {
        long idx = k;
        if (is360) idx = ((k % full) + full) % full;
        if (idx < 0 || idx >= static_cast<long>(scan.count)) continue;
        const Vec2& d = w.ray_dir[static_cast<std::size_t>(idx)];
        double rp = std::numeric_limits<double>::infinity();
        double incidence = 0.0;  // |cos| between the ray and the normal of the wall it hits
        int hit = -1;
        for (int sk = 0; sk < 3; ++sk) {
          const Segment& s = segs[static_cast<std::size_t>(sk)];
          const double t = s.rayHit(sensor, d);
          if (t < rp) {
            rp = t;
            hit = sk;
            const Vec2& e = seg_dir[static_cast<std::size_t>(sk)];
            incidence = std::abs(d.x() * e.y() - d.y() * e.x());
          }
        }
        if (!(rp < r_cap - cfg.free_space_margin)) continue;
        const double ro = scan.ranges[idx];
        const bool no_return = !std::isfinite(ro) || ro > r_cap;
        const bool beyond = no_return || ro > rp + cfg.free_space_margin;
        // Expected visibility: the wall should return this ray unless something nearer hides it.
        if (no_return || ro > rp - cfg.free_space_margin - 0.05 / std::max(incidence, 0.02)) {
          const auto hk = static_cast<std::size_t>(hit);
          ++sc.expected_points[hk];
          sc.expected_strong[hk] += incidence >= 0.25;
          const Vec2 dq = sensor + rp * d - c;
          const double along = hit == 2 ? -sh * dq.x() + ch * dq.y() : ch * dq.x() + sh * dq.y();
          elo[hk] = std::min(elo[hk], along);
          ehi[hk] = std::max(ehi[hk], along);
        }
        // Grazing rays predict ranges that a centimetre of pose error moves by metres: weak
        // evidence, used only for refined poses and only when the ray went far past the wall.
        if (incidence < 0.25) {
          if (!grazing || incidence < 0.05) continue;
          ++sc.predicted;
          if (no_return || ro > rp + cfg.free_space_margin + 0.1 / incidence) {
            ++sc.violations;
            violated += rp * dtheta;
          }
          continue;
        }
        ++sc.predicted;
        if (beyond) {
          ++sc.violations;
          violated += rp * dtheta;
        }
      }
      for (std::size_t k = 0; k < 3; ++k) sc.expected_extent[k] = std::max(0.0, ehi[k] - elo[k]);
    }
    sc.value = support - misfit - 2.0 * violated;
    return sc;
  };

  std::vector<std::pair<Score, Pose2>> scored;
  for (const Pose2& h : hyps) scored.emplace_back(score(h, nullptr, cfg.fit_gate, false), h);
  std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first.value > b.first.value; });

  // --- Stage 5b: refine the best few distinct hypotheses, keep the best refined one. A
  // hypothesis built from one wall can be 0.3 m off along it and rank third before refinement.
  constexpr std::size_t kMaxRefined = 4;
  struct Refined {
    Pose2 pose;
    TemplateFit fit;
    Score sc;
  };
  std::vector<Refined> refined;
  for (const auto& [sc0, h0] : scored) {
    if (refined.size() >= kMaxRefined || sc0.inliers < 2 * cfg.min_wall_points || sc0.value < 0.1 * scored.front().first.value) break;
    Pose2 h = h0;
    TemplateFit fit;
    for (int pass = 0; pass < 2; ++pass) {
      w.fitpts.clear();
      score(h, &w.fitpts, cfg.fit_gate, false);
      strided(w.fitpts, cfg.max_fit_points / 4, w.tmp);  // candidates: coarse; the final fit polishes
      TemplateFitConfig fc = cfg.fit;
      fc.covariance = false;
      fc.max_iterations = std::min(fc.max_iterations, 6);  // candidates start close; the final fit polishes
      fit = fitDockTemplate(tpl, w.tmp, sensor, h, fc);
      const bool moved = (fit.dock.position() - h.position()).norm() > 0.1 || std::abs(wrapAngle(fit.dock.psi - h.psi)) > 0.03;
      h = fit.dock;
      if (!moved) break;
    }
    bool dup = false;
    for (const Refined& r : refined) {
      if ((r.pose.position() - h.position()).norm() < 0.3 && std::abs(wrapAngle(r.pose.psi - h.psi)) < degToRad(10.0)) dup = true;
    }
    if (!dup) refined.push_back({h, fit, score(h, nullptr, cfg.fit_gate, true)});
  }
  if (refined.empty()) return finish();
  std::sort(refined.begin(), refined.end(), [](const Refined& a, const Refined& b) { return a.sc.value > b.sc.value; });
  Refined best = refined[0];
  // Final fit with the covariance, on the points of the chosen pose.
  w.fitpts.clear();
  score(best.pose, &w.fitpts, cfg.fit_gate, false);
  strided(w.fitpts, cfg.max_fit_points, w.tmp);
  best.fit = fitDockTemplate(tpl, w.tmp, sensor, best.pose, cfg.fit);
  best.pose = best.fit.dock;
  best.sc = score(best.pose, nullptr, cfg.fit_gate, true);

  // --- Decision and quality.
  int visible = 0, missing = 0;
  constexpr int kMinPartialPoints = 8, kMinGrazingPoints = 6;
  std::array<bool, 3> vis{};
  for (int k = 0; k < 3; ++k) {
    const auto ki = static_cast<std::size_t>(k);
    // A wall counts as seen with min_wall_points inliers over min_wall_extent, or, where the
    // viewpoint lets it give fewer (seen at a grazing angle, partly occluded), with most of
    // what the ray-cast template says it can give (never fewer than kMinPartialPoints).
    const int pts = best.sc.wall_points[ki], exp_pts = best.sc.expected_points[ki];
    const double ext = best.sc.wall_extent[ki];
    const bool full_wall = pts >= cfg.min_wall_points && ext >= cfg.min_wall_extent;
    const bool partial = exp_pts >= kMinPartialPoints &&
                         pts >= std::max(kMinPartialPoints, static_cast<int>(std::ceil(0.6 * exp_pts))) &&
                         ext >= std::max(0.3, 0.6 * best.sc.expected_extent[ki]);
    // Seen only at a grazing angle (the template predicts fewer than min_wall_points non-grazing
    // returns): a few points spread over the full extent are all it can give.
    const bool grazing_wall = best.sc.expected_strong[ki] < cfg.min_wall_points && pts >= kMinGrazingPoints &&
                              ext >= cfg.min_wall_extent;
    vis[ki] = full_wall || partial || grazing_wall;
    visible += vis[ki];
    // A wall the template says is clearly in view but that returned (almost) nothing.
    missing += !vis[ki] && best.sc.expected_strong[ki] >= cfg.min_wall_points;
  }
  static constexpr double kWallQuality[4] = {0.0, 0.25, 0.8, 1.0};
  const double q_walls = kWallQuality[visible] * (missing ? 0.5 : 1.0);
  const double q_fit = std::clamp(1.0 - (best.fit.rms - 0.12) / 0.13, 0.0, 1.0);
  const double q_free = std::clamp(1.0 - 4.0 * best.sc.violations / std::max(1, best.sc.predicted), 0.0, 1.0);
  double q_amb = 1.0;
  if (refined.size() > 1 && best.sc.value > 0) {
    q_amb = std::clamp((best.sc.value - refined[1].sc.value) / (0.15 * best.sc.value), 0.0, 1.0);
  }
  m.quality = q_walls * q_fit * q_free * q_amb;
  m.visible_walls = visible;
  m.num_points = best.sc.inliers;
  m.fit_rms = best.fit.rms;
  m.detected = visible >= 2 && m.quality >= cfg.min_quality;

  // --- Stage 6: outputs in the world frame (eq. 17-18).
  m.dock = vessel.compose(best.pose);
  m.entry = tpl.entryPoint(m.dock);
  Eigen::Matrix3d Rw = Eigen::Matrix3d::Identity();
  Rw.topLeftCorner<2, 2>() << std::cos(vessel.psi), -std::sin(vessel.psi), std::sin(vessel.psi), std::cos(vessel.psi);
  m.covariance = Rw * best.fit.covariance * Rw.transpose();
  m.walls = dockWalls(tpl, m.dock, vessel, cfg.footprint, &m.min_clearance);
  for (int k = 0; k < 3; ++k) {
    m.walls[static_cast<std::size_t>(k)].num_points = best.sc.wall_points[static_cast<std::size_t>(k)];
    m.walls[static_cast<std::size_t>(k)].visible = vis[static_cast<std::size_t>(k)];
  }
  return finish();
}

}  // namespace berth::perception
