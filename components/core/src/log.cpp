#include "berth/core/log.hpp"

#include <iostream>
#include <mutex>

namespace berth {
namespace {
std::string& nodeName() {
  static std::string name = "berth";
  return name;
}
}  // namespace

const std::string& processNodeName() { return nodeName(); }
void setProcessNodeName(const std::string& name) { nodeName() = name; }

void logLine(const std::string& node, const std::string& level, const std::string& text) {
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  std::cerr << "[" << node << "] " << level << ": " << text << std::endl;
}

}  // namespace berth
