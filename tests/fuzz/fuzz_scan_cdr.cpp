// libFuzzer target: the recorded-sample CDR decoder of berth_detect --bag (LaserScan and the
// Odometry pose; berth/perception/scan_cdr.hpp). The first byte picks the type, the rest is the
// sample. Contract: only CdrDecodeError may come out; a decoded scan has a usable geometry and
// no more ranges than the sample had bytes for; a decoded pose is finite.
#include "berth/perception/scan_cdr.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace bp = berth::perception;
  if (size < 1) return 0;
  try {
    if (data[0] & 1) {
      const bp::StampedPose p = bp::decodeOdometryPoseCdr(data + 1, size - 1);
      if (!p.pose.finite()) std::abort();
    } else {
      const bp::StampedScan s = bp::decodeLaserScanCdr(data + 1, size - 1);
      if (s.scan.ranges.size() * 4 > size || bp::scanGeometryProblem(s.scan.view())) std::abort();
    }
  } catch (const bp::CdrDecodeError&) {
  }
  return 0;
}
