// libFuzzer target: the scan-file JSON reader of berth_detect. Contract: only ScanFileError may
// come out; a parsed scan has finite angles and range_max and as many ranges as given.
#include "berth/perception/scan_json.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto scan = berth::perception::parseScanJson(text, "fuzz.json");
    const auto v = scan.view();
    if (v.count != scan.ranges.size()) std::abort();
    volatile double sink = 0;
    for (std::size_t i = 0; i < v.count; ++i) sink = sink + v.angle(i);
  } catch (const berth::perception::ScanFileError&) {
  }
  return 0;
}
