// Plain-CDR reading of the two recorded message types berth_detect needs.
#include "berth/perception/scan_cdr.hpp"

#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

namespace berth::perception {
namespace {

constexpr std::size_t kEncapsulation = 4;

class CdrIn {
 public:
  CdrIn(const std::uint8_t* data, std::size_t size, const char* type) : p_(data), n_(size), type_(type) {
    if (size < kEncapsulation) fail("encapsulation header", "4 bytes, got " + std::to_string(size));
    // 0x0000 CDR big-endian, 0x0001 CDR little-endian (final types: no parameter lists).
    if (data[0] != 0 || data[1] > 1) {
      fail("encapsulation header", "plain CDR (00 00 or 00 01), got " + hex(data[0]) + " " + hex(data[1]));
    }
    little_ = data[1] == 1;
    i_ = kEncapsulation;
  }

  template <class T>
  T read(const char* field) {
    align(sizeof(T));
    need(sizeof(T), field);
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, p_ + i_, sizeof(T));
    if (little_ != hostLittle()) {
      for (std::size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
    }
    i_ += sizeof(T);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }

  std::string string(const char* field) {
    const std::uint32_t len = read<std::uint32_t>(field);
    if (len == 0) fail(field, "a string length >= 1 (it counts the terminating NUL)");
    need(len, field);
    if (p_[i_ + len - 1] != 0) fail(field, "a NUL-terminated string");
    std::string s(reinterpret_cast<const char*>(p_ + i_), len - 1);
    i_ += len;
    return s;
  }

  /// A sequence<float>: its length may not promise more elements than the bytes left hold.
  std::vector<float> floats(const char* field) {
    const std::uint32_t count = read<std::uint32_t>(field);
    if (count > (n_ - i_) / 4) {
      fail(field, std::to_string(count) + " floats, but only " + std::to_string(n_ - i_) + " bytes are left");
    }
    std::vector<float> v(count);
    for (auto& x : v) x = read<float>(field);
    return v;
  }

  void skip(std::size_t bytes, std::size_t alignment, const char* field) {
    align(alignment);
    need(bytes, field);
    i_ += bytes;
  }

  [[noreturn]] void fail(const std::string& field, const std::string& expected) const {
    throw CdrDecodeError(std::string(type_) + " CDR: field " + field + " at byte " + std::to_string(i_) +
                         ": expected " + expected);
  }

 private:
  static bool hostLittle() {
    const std::uint16_t one = 1;
    std::uint8_t b;
    std::memcpy(&b, &one, 1);
    return b == 1;
  }
  static std::string hex(std::uint8_t b) {
    const char* d = "0123456789abcdef";
    return {d[b >> 4], d[b & 15]};
  }
  void align(std::size_t a) {
    const std::size_t rel = i_ - kEncapsulation;
    i_ += (a - rel % a) % a;
    if (i_ > n_) i_ = n_;
  }
  void need(std::size_t bytes, const char* field) const {
    if (n_ - i_ < bytes) {
      fail(field, std::to_string(bytes) + " more bytes, but the sample ends (" + std::to_string(n_) + " bytes)");
    }
  }

  const std::uint8_t* p_;
  std::size_t n_, i_ = 0;
  const char* type_;
  bool little_ = true;
};

double stampOf(CdrIn& in) {
  const auto sec = in.read<std::int32_t>("header.stamp.sec");
  const auto nsec = in.read<std::uint32_t>("header.stamp.nanosec");
  return sec + 1e-9 * nsec;
}

}  // namespace

StampedScan decodeLaserScanCdr(const std::uint8_t* data, std::size_t size) {
  CdrIn in(data, size, "sensor_msgs/msg/LaserScan");
  StampedScan s;
  s.stamp = stampOf(in);
  s.frame_id = in.string("header.frame_id");
  s.scan.angle_min = in.read<float>("angle_min");
  in.read<float>("angle_max");
  s.scan.angle_increment = in.read<float>("angle_increment");
  in.read<float>("time_increment");
  in.read<float>("scan_time");
  s.scan.range_min = in.read<float>("range_min");
  s.scan.range_max = in.read<float>("range_max");
  s.scan.ranges = in.floats("ranges");
  in.floats("intensities");
  // The geometry the detector relies on, as the scan-file reader checks it.
  if (const auto problem = scanGeometryProblem(s.scan.view())) {
    throw CdrDecodeError("sensor_msgs/msg/LaserScan CDR: field " + *problem);
  }
  return s;
}

StampedPose decodeOdometryPoseCdr(const std::uint8_t* data, std::size_t size) {
  CdrIn in(data, size, "nav_msgs/msg/Odometry");
  StampedPose p;
  p.stamp = stampOf(in);
  in.string("header.frame_id");
  in.string("child_frame_id");
  const double x = in.read<double>("pose.pose.position.x");
  const double y = in.read<double>("pose.pose.position.y");
  in.read<double>("pose.pose.position.z");
  const double qx = in.read<double>("pose.pose.orientation.x");
  const double qy = in.read<double>("pose.pose.orientation.y");
  const double qz = in.read<double>("pose.pose.orientation.z");
  const double qw = in.read<double>("pose.pose.orientation.w");
  in.skip(36 * sizeof(double), 8, "pose.covariance");
  // The yaw of the quaternion, as berth_perception takes it (berth/common/conversions.hpp).
  p.pose = {x, y, std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))};
  if (!p.pose.finite()) in.fail("pose.pose", "a finite position and orientation");
  return p;
}

}  // namespace berth::perception
