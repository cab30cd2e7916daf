// berth_sec_probe: a tiny DDS participant for the security tests. Its identity comes from the
// environment like every component's (BERTH_SECURITY_DIR, BERTH_SECURITY_IDENTITY; unset: no
// security at all, the "participant without a certificate").
//
//   berth_sec_probe --domain D --node NAME --mode MODE --seconds S [--tag TAG]
//   MODE: listen-scan     count /scan samples, print "received scan N"
//         listen-thrust   count /cmd_thrust samples per writer tag (header.frame_id), print
//                         "received thrust TAG N" for every tag seen and "received thrust total N"
//         write-scan      publish /scan at 20 Hz
//         write-thrust    publish /cmd_thrust at 20 Hz with header.frame_id = TAG
//         listen-estop    count /estop samples (latched reader) by value, print "received estop
//                         true N" and "received estop false M"
//         write-estop     publish /estop (latched QoS) at 20 Hz, data = (TAG == "true")
// Prints "ready" once its endpoint exists. Exit 0; 3 when the endpoint cannot be created
// (e.g. access control forbids it: "create failed: ..."); 1 on any other error.
#include "berth/common/dds.hpp"

#include <cstdlib>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace bd = berth::dds;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  std::map<std::string, std::string> a;
  for (int i = 1; i + 1 < argc; i += 2) a[argv[i]] = argv[i + 1];
  if (!a.count("--domain") || !a.count("--node") || !a.count("--mode")) {
    std::cerr << "usage: berth_sec_probe --domain D --node NAME --mode MODE [--seconds S] [--tag TAG]\n";
    return 2;
  }
  const int domain = std::atoi(a["--domain"].c_str());
  const std::string mode = a["--mode"];
  const double seconds = a.count("--seconds") ? std::atof(a["--seconds"].c_str()) : 5.0;
  const std::string tag = a.count("--tag") ? a["--tag"] : a["--node"];
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  try {
    bd::Participant part(domain, a["--node"]);
    if (mode == "listen-scan") {
      std::atomic<int> n{0};
      auto sub = part.subscribe<sensor_msgs::msg::LaserScan>("/scan", bd::QosProfile::kSensorData,
                                                             [&](const auto&, const auto&) { n.fetch_add(1); });
      std::cout << "ready" << std::endl;
      std::this_thread::sleep_until(end);
      std::cout << "received scan " << n.load() << std::endl;
    } else if (mode == "listen-thrust") {
      std::mutex m;
      std::map<std::string, int> by_tag;
      auto sub = part.subscribe<berth_msgs::msg::ThrustCommand>(
          "/cmd_thrust", bd::QosProfile::kDefault, [&](const berth_msgs::msg::ThrustCommand& c, const auto&) {
            std::lock_guard<std::mutex> l(m);
            ++by_tag[c.header().frame_id()];
          });
      std::cout << "ready" << std::endl;
      std::this_thread::sleep_until(end);
      std::lock_guard<std::mutex> l(m);
      int total = 0;
      for (const auto& [t, k] : by_tag) {
        std::cout << "received thrust " << t << " " << k << std::endl;
        total += k;
      }
      std::cout << "received thrust total " << total << std::endl;
    } else if (mode == "listen-estop") {
      std::atomic<int> on{0}, off{0};
      auto sub = part.subscribe<std_msgs::msg::Bool>("/estop", bd::QosProfile::kLatched,
                                                     [&](const std_msgs::msg::Bool& b, const auto&) {
                                                       (b.data() ? on : off).fetch_add(1);
                                                     });
      std::cout << "ready" << std::endl;
      std::this_thread::sleep_until(end);
      std::cout << "received estop true " << on.load() << std::endl;
      std::cout << "received estop false " << off.load() << std::endl;
    } else if (mode == "write-scan" || mode == "write-thrust" || mode == "write-estop") {
      std::unique_ptr<bd::Publisher<sensor_msgs::msg::LaserScan>> scan;
      std::unique_ptr<bd::Publisher<berth_msgs::msg::ThrustCommand>> thrust;
      std::unique_ptr<bd::Publisher<std_msgs::msg::Bool>> estop;
      try {
        if (mode == "write-scan") {
          scan = part.publisher<sensor_msgs::msg::LaserScan>("/scan", bd::QosProfile::kSensorData);
        } else if (mode == "write-estop") {
          estop = part.publisher<std_msgs::msg::Bool>("/estop", bd::QosProfile::kLatched);
        } else {
          thrust = part.publisher<berth_msgs::msg::ThrustCommand>("/cmd_thrust", bd::QosProfile::kDefault);
        }
      } catch (const bd::DdsError& e) {
        std::cout << "create failed: " << e.what() << std::endl;
        return 3;
      }
      std::cout << "ready" << std::endl;
      int published = 0, max_matched = 0;
      for (std::uint64_t k = 0; std::chrono::steady_clock::now() < end; ++k) {
        if (scan) {
          sensor_msgs::msg::LaserScan s;
          s.header().frame_id(tag);
          s.ranges(std::vector<float>(360, 5.0f));
          if (scan->publish(s)) ++published;
          max_matched = std::max(max_matched, scan->matched());
        } else if (estop) {
          std_msgs::msg::Bool b;
          b.data(tag == "true");
          if (estop->publish(b)) ++published;
          max_matched = std::max(max_matched, estop->matched());
        } else {
          berth_msgs::msg::ThrustCommand c;
          c.header().frame_id(tag);
          c.step(k);
          c.thrust({100.0, 100.0, 0.0, 0.0});
          if (thrust->publish(c)) ++published;
          max_matched = std::max(max_matched, thrust->matched());
        }
        std::this_thread::sleep_for(50ms);
      }
      std::cout << "published " << published << " matched " << max_matched << std::endl;
    } else {
      std::cerr << "berth_sec_probe: unknown --mode " << mode << "\n";
      return 2;
    }
  } catch (const std::exception& e) {
    std::cout << "error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
