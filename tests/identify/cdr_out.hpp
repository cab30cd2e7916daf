// CDR bytes as the wire has them (little-endian, alignment from the end of the 4-byte header):
// the hand-built samples of the identification tests' decoder cases (test_identify.cpp,
// test_identify_measured.cpp), which link no DDS type.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace berth::identify_test {

struct CdrOut {
  std::vector<std::uint8_t> b{0, 1, 0, 0};
  template <class T>
  void put(T v) {
    while ((b.size() - 4) % sizeof(T)) b.push_back(0);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    b.insert(b.end(), p, p + sizeof(T));
  }
  void str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
  }
  void stamp(double t) {  // builtin_interfaces/Time
    const double sec = std::floor(t);
    put<std::int32_t>(static_cast<std::int32_t>(sec));
    put<std::uint32_t>(static_cast<std::uint32_t>(std::lround((t - sec) * 1e9)));
  }
};

}  // namespace berth::identify_test
