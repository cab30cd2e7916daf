// Logging helpers shared by the component mains: one line per event on stderr, prefixed with
// the node name ("[berth_sim] WARN: ..."), and a rate-limited warning for bad input that may
// arrive at sample rate (one line per 2 s, with the running count).
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace berth {

/// The node name of this process (set by runComponent(); "berth" before that).
const std::string& processNodeName();
void setProcessNodeName(const std::string& name);

/// Writes "[node] LEVEL: text" to stderr, whole lines even from several threads.
void logLine(const std::string& node, const std::string& level, const std::string& text);

/// Fixed-point text of a number; "nan", "inf", "-inf" for non-finite values.
inline std::string formatFixed(double v, int precision) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

class RateLimitedWarning {
 public:
  explicit RateLimitedWarning(std::chrono::milliseconds period = std::chrono::seconds(2)) : period_(period) {}
  void warn(const std::string& text) {
    const auto now = std::chrono::steady_clock::now();
    ++count_;
    if (count_ == 1 || now - last_ > period_) {
      logLine(processNodeName(), "WARN", text + (count_ > 1 ? " (" + std::to_string(count_) + " so far)" : ""));
      last_ = now;
    }
  }
  std::uint64_t count() const { return count_; }

 private:
  std::chrono::milliseconds period_;
  std::chrono::steady_clock::time_point last_{};
  std::uint64_t count_ = 0;
};

}  // namespace berth
