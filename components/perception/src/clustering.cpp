// Grid DBSCAN (exact): cells of side eps/sqrt(2) so that any two points of one cell are within
// eps; a point's eps-neighbours lie in the 5x5 block of cells around its own.
#include "berth/perception/clustering.hpp"

#include "pcl_stages.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace berth::perception {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(static_cast<std::size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      auto& p = parent[static_cast<std::size_t>(a)];
      p = parent[static_cast<std::size_t>(p)];
      a = p;
    }
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
};

Clustering gridDbscan(const std::vector<Vec2>& pts, const DbscanConfig& cfg) {
  const int n = static_cast<int>(pts.size());
  Clustering out;
  out.labels.assign(pts.size(), kNoise);
  if (n == 0) return out;
  const double eps2 = cfg.eps * cfg.eps;
  const double cell = cfg.eps / std::sqrt(2.0);
  Vec2 lo = pts[0], hi = pts[0];
  for (const Vec2& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const long nx = static_cast<long>((hi.x() - lo.x()) / cell) + 1;
  const long ny = static_cast<long>((hi.y() - lo.y()) / cell) + 1;
  if (nx * ny > (1L << 22)) {  // points spread too far for a dense grid: fall back
    DbscanConfig k = cfg;
    k.search = NeighbourSearch::KdTree;
    return kdTreeDbscan(pts, k);
  }
  const int ncells = static_cast<int>(nx * ny);
  std::vector<int> cell_of(pts.size());
  std::vector<int> start(static_cast<std::size_t>(ncells) + 1, 0);
  for (int i = 0; i < n; ++i) {
    const long cx = static_cast<long>((pts[i].x() - lo.x()) / cell);
    const long cy = static_cast<long>((pts[i].y() - lo.y()) / cell);
    cell_of[i] = static_cast<int>(cx * ny + cy);
    ++start[static_cast<std::size_t>(cell_of[i]) + 1];
  }
  for (int c = 0; c < ncells; ++c) start[c + 1] += start[c];
  std::vector<int> order(pts.size());
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int i = 0; i < n; ++i) order[fill[cell_of[i]]++] = i;
  }
  auto forNeighbourCells = [&](int c, auto&& fn) {
    const long cx = c / ny, cy = c % ny;
    for (long dx = -2; dx <= 2; ++dx) {
      const long x = cx + dx;
      if (x < 0 || x >= nx) continue;
      for (long dy = -2; dy <= 2; ++dy) {
        if ((dx == -2 || dx == 2) && (dy == -2 || dy == 2)) continue;  // corners are > eps away
        const long y = cy + dy;
        if (y < 0 || y >= ny) continue;
        if (fn(static_cast<int>(x * ny + y))) return;
      }
    }
  };

  // Core points.
  std::vector<char> core(pts.size(), 0);
  for (int c = 0; c < ncells; ++c) {
    const int cnt = start[c + 1] - start[c];
    if (cnt == 0) continue;
    if (cnt >= cfg.min_points) {
      for (int k = start[c]; k < start[c + 1]; ++k) core[order[k]] = 1;
      continue;
    }
    for (int k = start[c]; k < start[c + 1]; ++k) {
      const int i = order[k];
      int count = 0;
      forNeighbourCells(c, [&](int nc) {
        for (int m = start[nc]; m < start[nc + 1]; ++m) {
          if ((pts[order[m]] - pts[i]).squaredNorm() <= eps2 && ++count >= cfg.min_points) return true;
        }
        return false;
      });
      core[i] = count >= cfg.min_points;
    }
  }

  // Link cells holding core points: union-find on cells.
  UnionFind uf(ncells);
  std::vector<char> core_cell(static_cast<std::size_t>(ncells), 0);
  for (int i = 0; i < n; ++i) {
    if (core[i]) core_cell[cell_of[i]] = 1;
  }
  auto linked = [&](int a, int b) {
    for (int k = start[a]; k < start[a + 1]; ++k) {
      const int i = order[k];
      if (!core[i]) continue;
      for (int m = start[b]; m < start[b + 1]; ++m) {
        const int j = order[m];
        if (core[j] && (pts[i] - pts[j]).squaredNorm() <= eps2) return true;
      }
    }
    return false;
  };
  for (int pass = 0; pass < 2; ++pass) {  // adjacent cells first: most later checks are then skipped
    for (int c = 0; c < ncells; ++c) {
      if (!core_cell[c]) continue;
      forNeighbourCells(c, [&](int nc) {
        if (nc <= c || !core_cell[nc]) return false;
        const long ddx = std::abs(nc / ny - c / ny), ddy = std::abs(nc % ny - c % ny);
        const bool adjacent = ddx <= 1 && ddy <= 1;
        if ((pass == 0) != adjacent) return false;
        if (uf.find(c) != uf.find(nc) && linked(c, nc)) uf.unite(c, nc);
        return false;
      });
    }
  }

  // Labels: clusters numbered by their first point; border points join the first core cell found.
  std::vector<int> root_label(static_cast<std::size_t>(ncells), -1);
  for (int i = 0; i < n; ++i) {
    int root = -1;
    if (core[i]) {
      root = uf.find(cell_of[i]);
    } else {
      int best = -1;
      double best_d = eps2;
      forNeighbourCells(cell_of[i], [&](int nc) {
        if (!core_cell[nc]) return false;
        for (int m = start[nc]; m < start[nc + 1]; ++m) {
          const int j = order[m];
          const double d2 = (pts[i] - pts[j]).squaredNorm();
          if (core[j] && d2 <= best_d) {
            best_d = d2;
            best = j;
          }
        }
        return false;
      });
      if (best >= 0) root = uf.find(cell_of[best]);
    }
    if (root < 0) continue;
    int& lab = root_label[static_cast<std::size_t>(root)];
    if (lab < 0) lab = out.num_clusters++;
    out.labels[i] = lab;
  }
  return out;
}

}  // namespace

Clustering dbscan(const std::vector<Vec2>& points, const DbscanConfig& config) {
  if (config.search == NeighbourSearch::KdTree) return kdTreeDbscan(points, config);
  return gridDbscan(points, config);
}

}  // namespace berth::perception
