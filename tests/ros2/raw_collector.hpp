// Test helper: subscribes to ROS 2 topics with the raw-CDR type and keeps every sample's bytes,
// in arrival order, per topic.
#pragma once

#include "berth/common/dds.hpp"
#include "berth/record/raw_cdr.hpp"

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace berth::testing {

class RawCollector {
 public:
  explicit RawCollector(int domain) : part_(domain, "raw_collector") {}
  ~RawCollector() {
    for (auto* r : readers_) part_.deleteReader(r);
  }
  void subscribe(const std::string& topic, const std::string& ros_type, berth::dds::QosProfile profile) {
    auto qos = berth::dds::readerQos(profile);
    if (profile != berth::dds::QosProfile::kLatched) {
      qos.history().kind = eprosima::fastdds::dds::KEEP_ALL_HISTORY_QOS;
    }
    listeners_.push_back(std::make_unique<Listener>(this, topic));
    readers_.push_back(part_.createRawReader(topic, new berth::record::RawCdrType(berth::record::ddsTypeName(ros_type)),
                                             qos, profile, listeners_.back().get()));
  }
  std::vector<std::vector<std::uint8_t>> samples(const std::string& topic) {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_[topic];
  }
  std::size_t count(const std::string& topic) {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_[topic].size();
  }
  /// Waits until `topic`'s reader has matched at least `n` writers.
  bool waitMatched(const std::string& topic, int n, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    const auto matched = [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return matched_[topic] >= n;
    };
    while (std::chrono::steady_clock::now() < end) {
      if (matched()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return matched();
  }
  /// The topics subscribed to.
  std::vector<std::string> topics() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> out;
    for (const auto& l : listeners_) out.push_back(l->topic());
    return out;
  }
  /// Waits until `topic` has at least `n` samples.
  bool waitCount(const std::string& topic, std::size_t n, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (count(topic) >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return count(topic) >= n;
  }

 private:
  class Listener : public eprosima::fastdds::dds::DataReaderListener {
   public:
    Listener(RawCollector* c, std::string topic) : c_(c), topic_(std::move(topic)) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
      berth::record::RawCdrSample s;
      eprosima::fastdds::dds::SampleInfo info;
      while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        std::lock_guard<std::mutex> lock(c_->mutex_);
        c_->samples_[topic_].push_back(s.cdr);
      }
    }

    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& st) override {
      std::lock_guard<std::mutex> lock(c_->mutex_);
      c_->matched_[topic_] = st.current_count;
    }
    const std::string& topic() const { return topic_; }

   private:
    RawCollector* c_;
    std::string topic_;
  };
  berth::dds::Participant part_;
  std::vector<std::unique_ptr<Listener>> listeners_;
  std::vector<eprosima::fastdds::dds::DataReader*> readers_;
  std::mutex mutex_;
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> samples_;
  std::map<std::string, int> matched_;
};

}  // namespace berth::testing
