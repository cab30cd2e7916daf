#include "berth/common/diagnostics.hpp"

#include <algorithm>
#include <cstdio>

namespace berth::dds {

namespace {
diagnostic_msgs::msg::KeyValue kv(const std::string& k, const std::string& v) {
  diagnostic_msgs::msg::KeyValue x;
  x.key(k);
  x.value(v);
  return x;
}
std::string num(double v, int prec = 2) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}
}  // namespace

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(s * 1e9));
}

EndpointOptions writerOptions(std::chrono::nanoseconds deadline) {
  EndpointOptions o;
  o.deadline = deadline;
  o.liveliness_lease = kLivelinessLease;
  return o;
}

EndpointOptions readerOptions(std::chrono::nanoseconds deadline) {
  EndpointOptions o;
  o.deadline = deadline;
  return o;
}

const char* levelName(std::uint8_t level) {
  switch (level) {
    case diag_level::kOk: return "OK";
    case diag_level::kWarn: return "WARN";
    case diag_level::kError: return "ERROR";
    case diag_level::kStale: return "STALE";
  }
  return "?";
}

diagnostic_msgs::msg::DiagnosticStatus PeerTopic::evaluate(const std::string& node) {
  diagnostic_msgs::msg::DiagnosticStatus st;
  st.name(node + ": " + topic_);
  st.hardware_id(node);
  std::lock_guard<std::mutex> l(m_);
  const int matched = matched_ ? matched_() : 0;
  const int alive = alive_ ? alive_() : 0;
  const std::uint64_t misses = misses_ ? misses_() : 0;
  max_alive_ = std::max(max_alive_, alive);
  const std::int64_t last = last_ns_.load(std::memory_order_relaxed);
  const double age = last == 0 ? -1.0
                                : std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch() -
                                                                std::chrono::nanoseconds(last))
                                      .count();
  const std::uint64_t new_misses = misses - misses_reported_;
  misses_reported_ = misses;
  if (matched == 0) {
    st.level(diag_level::kStale);
    st.message("no publisher matched");
  } else if (alive == 0 && max_alive_ > 0) {
    st.level(diag_level::kStale);
    st.message("publisher lost liveliness (silent peer)");
  } else if (age > stale_after_s_) {
    st.level(diag_level::kStale);
    st.message("silent peer: no sample for " + num(age, 1) + " s");
  } else if (new_misses > 0) {
    st.level(diag_level::kWarn);
    st.message("deadline missed " + std::to_string(new_misses) + " time(s) since the last report");
  } else if (age < 0) {
    st.level(diag_level::kWarn);
    st.message("no sample received yet");
  } else {
    st.level(diag_level::kOk);
    st.message("receiving");
  }
  st.values().push_back(kv("topic", topic_));
  st.values().push_back(kv("matched_writers", std::to_string(matched)));
  st.values().push_back(kv("alive_writers", std::to_string(alive)));
  st.values().push_back(kv("deadline_misses", std::to_string(misses)));
  st.values().push_back(kv("samples", std::to_string(samples_.load(std::memory_order_relaxed))));
  st.values().push_back(kv("last_sample_age_s", age < 0 ? "never" : num(age, 3)));
  return st;
}

Diagnostics::Diagnostics(Participant& p, std::chrono::milliseconds period) : part_(p), period_(period) {
  pub_ = p.publisher<diagnostic_msgs::msg::DiagnosticArray>("/diagnostics", QosProfile::kDefault, writerOptions());
}

Diagnostics::~Diagnostics() { stop(); }

PeerTopic* Diagnostics::addPeer(const std::string& topic, double stale_after_s) {
  return &peers_.emplace_back(topic, stale_after_s);
}

void Diagnostics::setStatus(const std::string& name, std::uint8_t level, const std::string& message,
                            const std::vector<std::pair<std::string, std::string>>& values) {
  diagnostic_msgs::msg::DiagnosticStatus st;
  st.name(part_.nodeName() + ": " + name);
  st.hardware_id(part_.nodeName());
  st.level(level);
  st.message(message);
  for (const auto& [k, v] : values) st.values().push_back(kv(k, v));
  std::lock_guard<std::mutex> l(m_);
  for (auto& s : own_) {
    if (s.name() == st.name()) {
      s = st;
      return;
    }
  }
  own_.push_back(st);
}

void Diagnostics::start() {
  if (!thread_.joinable()) thread_ = std::thread([this] { loop(); });
}

void Diagnostics::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

diagnostic_msgs::msg::DiagnosticArray Diagnostics::collect() {
  diagnostic_msgs::msg::DiagnosticArray a;
  const auto wall = std::chrono::system_clock::now().time_since_epoch();
  a.header().stamp(toTimeMsg(std::chrono::duration<double>(wall).count()));
  for (auto& p : peers_) a.status().push_back(p.evaluate(part_.nodeName()));
  {
    std::lock_guard<std::mutex> l(m_);
    for (const auto& s : own_) a.status().push_back(s);
  }
  // Log each peer's level change once (the status itself goes out every period).
  last_levels_.resize(peers_.size(), 255);
  for (std::size_t i = 0; i < peers_.size(); ++i) {
    const auto& s = a.status()[i];
    if (s.level() != last_levels_[i]) {
      if (last_levels_[i] != 255 || s.level() != diag_level::kOk) {
        logLine(part_.nodeName(), s.level() == diag_level::kOk ? "INFO" : "WARN",
                std::string("diagnostics: ") + peers_[i].topic() + " " + levelName(s.level()) + ": " + s.message());
      }
      last_levels_[i] = s.level();
    }
  }
  return a;
}

void Diagnostics::loop() {
  auto next = std::chrono::steady_clock::now() + period_;
  while (!stop_.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (std::chrono::steady_clock::now() < next) continue;
    next += period_;
    auto a = collect();
    pub_->publish(a);
  }
}

}  // namespace berth::dds
