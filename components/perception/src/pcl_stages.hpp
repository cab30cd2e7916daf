// Private: the stages implemented with PCL (pcl_stages.cpp is the one file that includes PCL).
#pragma once

#include "berth/perception/clustering.hpp"

namespace berth::perception {

/// Reference DBSCAN with PCL's kd-tree radius search; same labelling rules as the grid version.
Clustering kdTreeDbscan(const std::vector<Vec2>& points, const DbscanConfig& config);

}  // namespace berth::perception
