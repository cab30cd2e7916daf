// The scan file of berth_detect (docs/perception.md):
//   {"angle_min": -3.14159, "angle_increment": 0.001745, "range_max": 50.0,
//    "range_min": 0.0 (optional), "ranges": [12.3, null, ...]}   null = no return (+inf)
// Other fields are ignored. A small strict JSON reader, no dependency. Every error throws
// ScanFileError naming the file, the field (and element) and what was expected.
#pragma once

#include "berth/perception/scan.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace berth::perception {

class ScanFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScanData {
  double angle_min = 0.0;
  double angle_increment = 0.0;
  double range_min = 0.0;
  double range_max = 0.0;
  std::vector<float> ranges;

  ScanView view() const { return {angle_min, angle_increment, range_min, range_max, ranges.data(), ranges.size()}; }
};

/// `origin` names the text in messages (the file name).
ScanData parseScanJson(const std::string& text, const std::string& origin);
ScanData readScanJson(const std::string& path);

}  // namespace berth::perception
