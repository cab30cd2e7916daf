// Grid DBSCAN (exact): cells of side eps/sqrt(2) so that any two points of one cell are within
// eps; a point's eps-neighbours lie in the 5x5 block of cells around its own.
#include "berth/perception/clustering.hpp"

#include "pcl_stages.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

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

/// Points binned into cells of side eps/sqrt(2), stored cell by cell (a counting sort).
struct CellGrid {
  long nx = 0, ny = 0;
  int ncells = 0;
  std::vector<int> cell_of;  ///< per point
  std::vector<int> start;    ///< per cell: its first entry in `order` (ncells + 1 entries)
  std::vector<int> order;    ///< point indices, cell by cell

  /// Calls fn(cell) for the cells of the 5x5 block around `c` that can hold eps-neighbours (the
  /// corners are > eps away) until it returns true.
  template <class Fn>
  void forNeighbourCells(int c, Fn&& fn) const {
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
  }
};

/// The grid of `pts` (not empty); nullopt when the points spread too far for a dense grid.
std::optional<CellGrid> binPoints(const std::vector<Vec2>& pts, double cell) {
  const int n = static_cast<int>(pts.size());
  Vec2 lo = pts[0], hi = pts[0];
  for (const Vec2& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  CellGrid g;
  g.nx = static_cast<long>((hi.x() - lo.x()) / cell) + 1;
  g.ny = static_cast<long>((hi.y() - lo.y()) / cell) + 1;
  if (g.nx * g.ny > (1L << 22)) return std::nullopt;
  g.ncells = static_cast<int>(g.nx * g.ny);
  g.cell_of.resize(pts.size());
  g.start.assign(static_cast<std::size_t>(g.ncells) + 1, 0);
  for (int i = 0; i < n; ++i) {
    const long cx = static_cast<long>((pts[i].x() - lo.x()) / cell);
    const long cy = static_cast<long>((pts[i].y() - lo.y()) / cell);
    g.cell_of[i] = static_cast<int>(cx * g.ny + cy);
    ++g.start[static_cast<std::size_t>(g.cell_of[i]) + 1];
  }
  for (int c = 0; c < g.ncells; ++c) g.start[c + 1] += g.start[c];
  g.order.resize(pts.size());
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (int i = 0; i < n; ++i) g.order[fill[g.cell_of[i]]++] = i;
  return g;
}

/// Per point: a core point? A cell with min_points points is all core.
std::vector<char> corePoints(const std::vector<Vec2>& pts, const CellGrid& g, const DbscanConfig& cfg) {
  const double eps2 = cfg.eps * cfg.eps;
  const auto& start = g.start;
  const auto& order = g.order;
  std::vector<char> core(pts.size(), 0);
  for (int c = 0; c < g.ncells; ++c) {
    const int cnt = start[c + 1] - start[c];
    if (cnt == 0) continue;
    if (cnt >= cfg.min_points) {
      for (int k = start[c]; k < start[c + 1]; ++k) core[order[k]] = 1;
      continue;
    }
    for (int k = start[c]; k < start[c + 1]; ++k) {
      const int i = order[k];
      int count = 0;
      g.forNeighbourCells(c, [&](int nc) {
        for (int m = start[nc]; m < start[nc + 1]; ++m) {
          if ((pts[order[m]] - pts[i]).squaredNorm() <= eps2 && ++count >= cfg.min_points) return true;
        }
        return false;
      });
      core[i] = count >= cfg.min_points;
    }
  }
  return core;
}

/// Cells holding core points, united where two of their core points are within eps.
UnionFind linkCoreCells(const std::vector<Vec2>& pts, const CellGrid& g, const std::vector<char>& core,
                        const std::vector<char>& core_cell, double eps2) {
  const auto& start = g.start;
  const auto& order = g.order;
  const long ny = g.ny;
  UnionFind uf(g.ncells);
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
    for (int c = 0; c < g.ncells; ++c) {
      if (!core_cell[c]) continue;
      g.forNeighbourCells(c, [&](int nc) {
        if (nc <= c || !core_cell[nc]) return false;
        const long ddx = std::abs(nc / ny - c / ny), ddy = std::abs(nc % ny - c % ny);
        const bool adjacent = ddx <= 1 && ddy <= 1;
        if ((pass == 0) != adjacent) return false;
        if (uf.find(c) != uf.find(nc) && linked(c, nc)) uf.unite(c, nc);
        return false;
      });
    }
  }
  return uf;
}

/// The nearest core point within eps of border point i, or -1.
int nearestCorePoint(const std::vector<Vec2>& pts, const CellGrid& g, const std::vector<char>& core,
                     const std::vector<char>& core_cell, double eps2, int i) {
  int best = -1;
  double best_d = eps2;
  g.forNeighbourCells(g.cell_of[i], [&](int nc) {
    if (!core_cell[nc]) return false;
    for (int m = g.start[nc]; m < g.start[nc + 1]; ++m) {
      const int j = g.order[m];
      const double d2 = (pts[i] - pts[j]).squaredNorm();
      if (core[j] && d2 <= best_d) {
        best_d = d2;
        best = j;
      }
    }
    return false;
  });
  return best;
}

Clustering gridDbscan(const std::vector<Vec2>& pts, const DbscanConfig& cfg) {
  const int n = static_cast<int>(pts.size());
  Clustering out;
  out.labels.assign(pts.size(), kNoise);
  if (n == 0) return out;
  const double eps2 = cfg.eps * cfg.eps;
  const std::optional<CellGrid> grid = binPoints(pts, cfg.eps / std::sqrt(2.0));
  if (!grid) {  // points spread too far for a dense grid: fall back
    DbscanConfig k = cfg;
    k.search = NeighbourSearch::KdTree;
    return kdTreeDbscan(pts, k);
  }
  const CellGrid& g = *grid;
  const std::vector<char> core = corePoints(pts, g, cfg);
  std::vector<char> core_cell(static_cast<std::size_t>(g.ncells), 0);
  for (int i = 0; i < n; ++i) {
    if (core[i]) core_cell[g.cell_of[i]] = 1;
  }
  UnionFind uf = linkCoreCells(pts, g, core, core_cell, eps2);

  // Labels: clusters numbered by their first point; border points join the nearest core point's.
  std::vector<int> root_label(static_cast<std::size_t>(g.ncells), -1);
  for (int i = 0; i < n; ++i) {
    int root = -1;
    if (core[i]) {
      root = uf.find(g.cell_of[i]);
    } else {
      const int best = nearestCorePoint(pts, g, core, core_cell, eps2, i);
      if (best >= 0) root = uf.find(g.cell_of[best]);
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
