#include "berth/mppi/tools/explore_vantage.hpp"

#include <algorithm>
#include <cmath>

namespace berth::mppi {

bool sideWallPairMidline(const std::vector<Segment>& walls, Segment& midline) {
  double best = 0.0;
  for (std::size_t i = 0; i < walls.size(); ++i) {
    for (std::size_t j = i + 1; j < walls.size(); ++j) {
      const Segment &a = walls[i], &b = walls[j];
      if (a.length() < 0.5 || b.length() < 0.5) continue;
      const Vec2 u = (a.b - a.a) / a.length();
      Vec2 ub = (b.b - b.a) / b.length();
      if (std::abs(u.dot(ub)) < std::cos(0.17)) continue;
      const Vec2 n{-u.y(), u.x()};
      const double sep = std::abs(n.dot(b.midpoint() - a.midpoint()));
      const double lo = std::max(std::min(u.dot(a.a), u.dot(a.b)), std::min(u.dot(b.a), u.dot(b.b)));
      const double hi = std::min(std::max(u.dot(a.a), u.dot(a.b)), std::max(u.dot(b.a), u.dot(b.b)));
      if (sep < 1.5 || sep > 8.0 || hi - lo < 0.5 * std::min(a.length(), b.length())) continue;
      if (hi - lo <= best) continue;
      best = hi - lo;
      const double lat = 0.5 * (n.dot(a.midpoint()) + n.dot(b.midpoint()));
      const double lo_all = std::min({u.dot(a.a), u.dot(a.b), u.dot(b.a), u.dot(b.b)});
      const double hi_all = std::max({u.dot(a.a), u.dot(a.b), u.dot(b.a), u.dot(b.b)});
      midline = {lo_all * u + lat * n, hi_all * u + lat * n};
    }
  }
  return best > 0.0;
}


bool ExploreVantage::next(const Vec2& p, const std::vector<Segment>& walls, Pose2& vantage) {
  Segment ref;
  Vec2 out_dir = Vec2::Zero();
  if (!s_.axis || !sideWallPairMidline(walls, ref)) {
    const Segment* best = nullptr;
    for (const auto& w : walls) {
      if (w.length() > 0.5 && (!best || w.length() > best->length())) best = &w;
    }
    if (!best) return false;
    ref = *best;
    const Vec2 u = (ref.b - ref.a) / ref.length();
    out_dir = {-u.y(), u.x()};
    if ((p - ref.a).dot(out_dir) < 0) out_dir = -out_dir;
  }
  const Vec2 u = (ref.b - ref.a) / ref.length();
  const Vec2 va = ref.a - s_.along * u + s_.out * out_dir;
  const Vec2 vb = ref.b + s_.along * u + s_.out * out_dir;
  // Keep the chosen end while the same wall is in view (its ends move a little between scans);
  // once its vantage is reached without a detection, try the other end.
  const Vec2 mid = ref.midpoint();
  if (end_ < 0 || (mid - ref_mid_).norm() > 2.0) end_ = (va - p).norm() <= (vb - p).norm() ? 0 : 1;
  ref_mid_ = mid;
  Vec2 target = end_ == 0 ? va : vb;
  if ((target - p).norm() < s_.reached) {
    end_ = 1 - end_;
    target = end_ == 0 ? va : vb;
  }
  const Vec2 end = end_ == 0 ? ref.a : ref.b;
  vantage = {target.x(), target.y(), std::atan2(end.y() - target.y(), end.x() - target.x())};
  return true;
}

}  // namespace berth::mppi
