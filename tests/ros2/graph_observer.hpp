// A plain Fast DDS participant that reads `ros_discovery_info` the way rmw_fastrtps does and
// remembers the latest sample of every participant, plus the endpoints it discovered (GUID and
// topic) — enough to check a Berth participant's graph entry against its real endpoints.
#pragma once

#include "berth/common/dds.hpp"
#include "berth/common/graph.hpp"

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <array>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace berth::testing {

using GidBytes = std::array<std::uint8_t, 16>;

/// GUID -> GID computed independently of graph.cpp: prefix then entity id, byte for byte.
inline GidBytes gidOf(const eprosima::fastrtps::rtps::GUID_t& g) {
  GidBytes b{};
  for (int i = 0; i < 12; ++i) b[i] = g.guidPrefix.value[i];
  for (int i = 0; i < 4; ++i) b[12 + i] = g.entityId.value[i];
  return b;
}

struct DiscoveredEndpoint {
  std::string topic, type;
  bool writer = false;
};

class GraphObserver : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit GraphObserver(int domain) {
    namespace fdds = eprosima::fastdds::dds;
    auto q = fdds::PARTICIPANT_QOS_DEFAULT;
    q.name("graph_observer");
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
        domain, q, this, fdds::StatusMask::none());
    type_ = fdds::TypeSupport(new rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType());
    type_.register_type(participant_);
    topic_ = participant_->create_topic(berth::dds::kDiscoveryInfoTopic, type_.get_type_name(),
                                        berth::dds::topicQos(berth::dds::QosProfile::kLatched));
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    auto rq = berth::dds::readerQos(berth::dds::QosProfile::kLatched);
    rq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    reader_ = subscriber_->create_datareader(topic_, rq);
  }
  ~GraphObserver() override {
    participant_->delete_contained_entities();
    eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  std::string typeName() const { return type_.get_type_name(); }

  /// Waits until the latest sample of some participant satisfies `pred`; returns it.
  std::optional<rmw_dds_common::msg::ParticipantEntitiesInfo> waitFor(
      const std::function<bool(const rmw_dds_common::msg::ParticipantEntitiesInfo&)>& pred,
      std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      rmw_dds_common::msg::ParticipantEntitiesInfo s;
      eprosima::fastdds::dds::SampleInfo info;
      while (reader_->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) latest_[s.gid().data()] = s;
      }
      for (const auto& [gid, sample] : latest_) {
        if (pred(sample)) return sample;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return std::nullopt;
  }

  /// Endpoints discovered so far, by GID, for the participant whose GUID prefix is `prefix`.
  std::map<GidBytes, DiscoveredEndpoint> endpointsOf(const GidBytes& participant_gid) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::map<GidBytes, DiscoveredEndpoint> out;
    for (const auto& [gid, ep] : endpoints_) {
      if (std::equal(gid.begin(), gid.begin() + 12, participant_gid.begin())) out.emplace(gid, ep);
    }
    return out;
  }

  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto gid = gidOf(info.info.guid());
    if (info.status == S::DISCOVERED_WRITER) {
      endpoints_[gid] = {info.info.topicName().to_string(), info.info.typeName().to_string(), true};
    } else if (info.status == S::REMOVED_WRITER) {
      endpoints_.erase(gid);
    }
  }
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto gid = gidOf(info.info.guid());
    if (info.status == S::DISCOVERED_READER) {
      endpoints_[gid] = {info.info.topicName().to_string(), info.info.typeName().to_string(), false};
    } else if (info.status == S::REMOVED_READER) {
      endpoints_.erase(gid);
    }
  }

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::TypeSupport type_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::map<GidBytes, rmw_dds_common::msg::ParticipantEntitiesInfo> latest_;
  std::mutex mutex_;
  std::map<GidBytes, DiscoveredEndpoint> endpoints_;
};

}  // namespace berth::testing
