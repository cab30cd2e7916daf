// Reading plain CDR without DDS: the serialized samples a rosbag2 bag stores (sqlite3 or MCAP)
// are the 4-byte encapsulation header, then plain CDR, little- or big-endian, with alignment
// counted from the end of that header (ROS 2 wire format, docs/ros2.md). The bag tools' decoders
// (berth_detect's LaserScan and Odometry, berth_identify's Odometry and ThrustCommand) read with
// this one cursor. Every error throws CdrDecodeError naming the type, the field, the byte offset
// and what was expected; a length field never allocates more than the bytes present.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace berth {

class CdrDecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CdrReader {
 public:
  static constexpr std::size_t kEncapsulation = 4;

  /// `type` names the message in errors (e.g. "nav_msgs/msg/Odometry").
  CdrReader(const std::uint8_t* data, std::size_t size, const char* type) : p_(data), n_(size), type_(type) {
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

  /// builtin_interfaces/Time in seconds: `prefix`.sec (int32), `prefix`.nanosec (uint32).
  double time(const std::string& prefix) {
    const auto sec = read<std::int32_t>((prefix + ".sec").c_str());
    const auto nsec = read<std::uint32_t>((prefix + ".nanosec").c_str());
    return sec + 1e-9 * nsec;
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

}  // namespace berth
