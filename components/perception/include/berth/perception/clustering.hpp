// DBSCAN of 2D points (stage 2). A point is a core point when at least `min_points` points
// (itself included, as scikit-learn counts) lie within `eps`; clusters are the connected sets of
// core points (core-core pairs closer than eps) plus their border points; the rest is noise.
//
// Two exact neighbour searches give the same clusters (a border point reachable from two clusters
// may join either): `Grid` (default) bins points into cells of eps/√2 — a dense cell is all core
// and one union — and links cells with union-find, O(n) for a scan; `KdTree` is the textbook
// region growing with PCL's kd-tree radius search (reference, ~10x slower).
// Labels are 0..num_clusters-1 numbered in order of each cluster's first point, or kNoise.
#pragma once

#include "berth/core/geometry.hpp"

#include <vector>

namespace berth::perception {

enum class NeighbourSearch { Grid, KdTree };

struct DbscanConfig {
  double eps = 0.5;     ///< neighbourhood radius (m)
  int min_points = 10;  ///< neighbours (self included) that make a core point
  NeighbourSearch search = NeighbourSearch::Grid;
};

inline constexpr int kNoise = -1;

struct Clustering {
  std::vector<int> labels;  ///< one per point: cluster id or kNoise
  int num_clusters = 0;
};

Clustering dbscan(const std::vector<Vec2>& points, const DbscanConfig& config);

}  // namespace berth::perception
