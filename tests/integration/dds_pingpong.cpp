// berth_bench_dds: DDS round trip of a 3600-range sensor_msgs/LaserScan answered by a
// berth_msgs/ThrustCommand between two processes (ping and pong), over real Fast DDS with
// Berth's QoS profiles. Doubles as the foundation's multi-process exchange test: the pong derives
// the thrusts from the scan, the ping checks every value and prints one JSON object.
//   berth_bench_dds --role pong --domain D [--count N]
//   berth_bench_dds --role ping --domain D [--count N] [--warmup W]
#include "berth/core/cli.hpp"
#include "berth/common/dds.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <optional>
#include <vector>

namespace cli = berth::cli;
namespace bdds = berth::dds;
namespace {

constexpr int kRays = 3600;

float rangeValue(std::uint32_t seq, int i) {
  if (i % 97 == 0) return std::numeric_limits<float>::infinity();  // REP 117 "no return"
  return 0.5f + 0.01f * static_cast<float>((i * 7 + seq) % 4000);
}

// What the pong answers: a function of every range, so a wrong or truncated scan shows.
berth_msgs::msg::ThrustCommand answer(const sensor_msgs::msg::LaserScan& s) {
  berth_msgs::msg::ThrustCommand c;
  c.header(s.header());
  double sum = 0;
  int inf = 0;
  for (float r : s.ranges()) {
    if (std::isinf(r)) ++inf; else sum += r;
  }
  c.step(s.header().stamp().nanosec());
  c.thrust({sum, static_cast<double>(inf), static_cast<double>(s.ranges().size()), s.angle_increment()});
  c.mode(berth_msgs::msg::ThrustCommand_Constants::MODE_DOCKING);
  return c;
}

template <class T>
class Mailbox {
 public:
  void put(const T& v) {
    std::lock_guard<std::mutex> l(m_);
    v_ = v;
    cv_.notify_all();
  }
  std::optional<T> take(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> l(m_);
    if (!cv_.wait_for(l, timeout, [&] { return v_.has_value(); })) return std::nullopt;
    auto out = std::move(v_);
    v_.reset();
    return out;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::optional<T> v_;
};

}  // namespace

int main(int argc, char** argv) {
  cli::CommandLine cl("berth_bench_dds", "DDS LaserScan/ThrustCommand ping-pong between two processes.");
  cl.addOption("--role", "ping|pong", "which side to run");
  cl.addOption("--domain", "N", "DDS domain id (default $ROS_DOMAIN_ID, else 0)");
  cl.addOption("--count", "N", "round trips (default 1000)");
  cl.addOption("--warmup", "N", "round trips not measured (default 50)");
  cl.addOption("--peer-timeout", "S", "seconds to wait for the other side (default 20)");
  cl.addSwitch("--help", "print this help");
  try {
    cl.parse(argc, argv);
    if (cl.has("--help")) {
      std::cout << cl.usage();
      return 0;
    }
    const std::string role = cl.value("--role").value_or("");
    if (role != "ping" && role != "pong") throw cli::UsageError("--role: expected ping or pong");
    const int domain = cli::resolveDomainId(cl);
    const long count = cl.integer("--count", 1, 10000000).value_or(1000);
    const long warmup = cl.integer("--warmup", 0, 100000).value_or(50);
    bdds::ShutdownSignal::install();

    bdds::Participant part(domain, role == "ping" ? "berth_bench_ping" : "berth_bench_pong");
    if (role == "pong") {
      auto pub = part.publisher<berth_msgs::msg::ThrustCommand>("/cmd_thrust", bdds::QosProfile::kDefault);
      Mailbox<sensor_msgs::msg::LaserScan> box;
      auto sub = part.subscribe<sensor_msgs::msg::LaserScan>(
          "/scan", bdds::QosProfile::kDefault, [&](const sensor_msgs::msg::LaserScan& s, const auto&) { box.put(s); });
      bdds::logLine(part.nodeName(), "INFO", "ready (participant id " + std::to_string(part.participantId()) + ")");
      long served = 0;
      while (!bdds::ShutdownSignal::requested() && served < count + warmup) {
        if (auto s = box.take(std::chrono::milliseconds(100))) {
          pub->publish(answer(*s));
          ++served;
        }
      }
      // Let the last reliable answer leave before the participant goes.
      bdds::ShutdownSignal::waitFor(std::chrono::milliseconds(500));
      return 0;
    }

    auto pub = part.publisher<sensor_msgs::msg::LaserScan>("/scan", bdds::QosProfile::kDefault);
    Mailbox<berth_msgs::msg::ThrustCommand> box;
    auto sub = part.subscribe<berth_msgs::msg::ThrustCommand>(
        "/cmd_thrust", bdds::QosProfile::kDefault,
        [&](const berth_msgs::msg::ThrustCommand& c, const auto&) { box.put(c); });
    bdds::logLine(part.nodeName(), "INFO", "ready (participant id " + std::to_string(part.participantId()) + ")");
    const double peer_timeout = cl.number("--peer-timeout").value_or(20.0);
    const auto t_wait = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long>(peer_timeout * 1000));
    while ((pub->matched() < 1 || sub->matched() < 1) && std::chrono::steady_clock::now() < t_wait) {
      if (bdds::ShutdownSignal::waitFor(std::chrono::milliseconds(10))) return 1;
    }
    if (pub->matched() < 1 || sub->matched() < 1) {
      std::cerr << "berth_bench_dds: no pong matched on domain " << domain << " within " << peer_timeout << " s\n";
      return 1;
    }
    bdds::ShutdownSignal::waitFor(std::chrono::milliseconds(200));  // let discovery settle both ways

    sensor_msgs::msg::LaserScan scan;
    scan.header().frame_id("lidar");
    scan.angle_min(static_cast<float>(-M_PI));
    scan.angle_increment(static_cast<float>(2 * M_PI / kRays));
    scan.angle_max(static_cast<float>(-M_PI + 2 * M_PI / kRays * (kRays - 1)));
    scan.range_min(0.1f);
    scan.range_max(50.0f);
    scan.scan_time(0.2f);
    scan.ranges().resize(kRays);
    std::vector<double> rtt_us;
    long errors = 0;
    for (long k = 0; k < count + warmup; ++k) {
      const auto seq = static_cast<std::uint32_t>(k + 1);
      double sum = 0;
      int inf = 0;
      for (int i = 0; i < kRays; ++i) {
        scan.ranges()[i] = rangeValue(seq, i);
        if (std::isinf(scan.ranges()[i])) ++inf; else sum += scan.ranges()[i];
      }
      scan.header().stamp().sec(static_cast<int32_t>(k / 5));
      scan.header().stamp().nanosec(seq);
      const auto t0 = std::chrono::steady_clock::now();
      pub->publish(scan);
      std::optional<berth_msgs::msg::ThrustCommand> reply;
      while (true) {
        reply = box.take(std::chrono::seconds(2));
        if (!reply || reply->step() == seq) break;  // drop a stale answer
      }
      const auto t1 = std::chrono::steady_clock::now();
      if (!reply) {
        std::cerr << "berth_bench_dds: no answer to scan " << seq << " within 2 s\n";
        ++errors;
        continue;
      }
      const auto& t = reply->thrust();
      const bool ok = std::abs(t[0] - sum) < 1e-6 * std::max(1.0, sum) && t[1] == inf && t[2] == kRays &&
                      std::abs(t[3] - scan.angle_increment()) < 1e-9 && reply->header().frame_id() == "lidar" &&
                      reply->header().stamp().sec() == scan.header().stamp().sec();
      if (!ok) {
        std::cerr << "berth_bench_dds: wrong answer to scan " << seq << ": sum " << t[0] << " vs " << sum << ", inf "
                  << t[1] << " vs " << inf << ", n " << t[2] << "\n";
        ++errors;
      }
      if (k >= warmup) rtt_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    std::sort(rtt_us.begin(), rtt_us.end());
    auto pct = [&](double q) {
      return rtt_us.empty() ? 0.0 : rtt_us[std::min(rtt_us.size() - 1, static_cast<std::size_t>(q * rtt_us.size()))];
    };
    std::printf(
        "{\"benchmark\": \"dds_roundtrip\", \"payload\": \"LaserScan 3600 ranges -> ThrustCommand\", \"count\": %zu, "
        "\"errors\": %ld, \"median_us\": %.1f, \"p99_us\": %.1f, \"max_us\": %.1f}\n",
        rtt_us.size(), errors, pct(0.5), pct(0.99), rtt_us.empty() ? 0.0 : rtt_us.back());
    return errors == 0 ? 0 : 1;
  } catch (const cli::UsageError& e) {
    std::cerr << "berth_bench_dds: " << e.what() << "\n\n" << cl.usage();
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "berth_bench_dds: error: " << e.what() << "\n";
    return 1;
  }
}
