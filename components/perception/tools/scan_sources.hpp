// The scans berth_detect runs on: scan files (JSON, docs/perception.md), folders of them, or the
// LaserScan topic of a rosbag2 bag (either storage, read by berth_bag, the DDS-free part of
// components/record; the CDR is decoded by berth/perception/scan_cdr.hpp). Every problem throws
// ScanSourceError naming the file or bag and what was expected.
#pragma once

#include "berth/core/geometry.hpp"
#include "berth/perception/scan_json.hpp"

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace berth::perception::tools {

class ScanSourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScanInput {
  std::string source;            ///< the file, or "<bag>:<topic>#<n>" (n counts the topic's messages from 0)
  std::optional<double> stamp;   ///< header stamp (s), bags only
  std::optional<Pose2> pose;     ///< vessel pose at the stamp from the bag's odometry, when it has any
  ScanData scan;
};

/// Each path as given: a file stays, a folder becomes its *.json files (not recursive) in name
/// order. A missing path, or a folder without scan files, throws.
std::vector<std::string> expandScanPaths(const std::vector<std::string>& paths);

struct BagScanOptions {
  std::string scan_topic = "/scan";
  std::string odom_topic = "/odom";  ///< empty: no poses
};

/// Every message of the scan topic in bag order, each with the odometry pose interpolated at its
/// stamp (between the two odometry samples around it, held at either end) when the bag has
/// odometry. Throws when the topic is missing, has another type, or a sample does not decode.
std::vector<ScanInput> readBagScans(const std::string& bag_dir, const BagScanOptions& options);

}  // namespace berth::perception::tools
