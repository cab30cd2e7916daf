// Berth's one DDS layer: RAII Fast DDS 2.9 participant, typed publishers and subscriptions, and
// the ROS 2 conventions that make raw Fast DDS look like any ROS 2 node on the wire:
//   - topic names mangled `/scan` -> `rt/scan` (namespaces kept, see rosTopicName);
//   - type names `pkg::msg::dds_::Name_` (from fastddsgen -typeros2, see messages.hpp);
//   - named QoS profiles that set every policy explicitly (Fast DDS's defaults differ);
//   - participant USER_DATA `enclave=/;`;
//   - listeners that log incompatible-QoS events instead of failing silently;
//   - the `ros_discovery_info` graph sample naming the node and its endpoints (graph.hpp), so
//     `ros2 node list` / `ros2 node info` see every component.
// Only this layer and the component mains include Fast DDS headers. Every failure to create
// an entity throws DdsError naming what failed.
#pragma once

#include "berth/core/log.hpp"
#include "berth/common/messages.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastcdr/exceptions/Exception.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

namespace berth::dds {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// ROS 2 QoS profiles (rmw_qos_profile_*), every policy set explicitly.
enum class QosProfile {
  kDefault,     ///< RELIABLE, VOLATILE, KEEP_LAST 10 (rmw_qos_profile_default)
  kSensorData,  ///< BEST_EFFORT, VOLATILE, KEEP_LAST 5 (rmw_qos_profile_sensor_data)
  kLatched,     ///< RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 (latched / tf_static)
  kClock,       ///< BEST_EFFORT, VOLATILE, KEEP_LAST 1 (rclcpp::ClockQoS)
};
const char* toString(QosProfile p);

/// Extra per-endpoint policies on top of a profile (issue 7: silent-peer detection).
struct EndpointOptions {
  std::chrono::nanoseconds deadline{0};        ///< 0: infinite
  std::chrono::nanoseconds liveliness_lease{0};  ///< 0: infinite (AUTOMATIC liveliness)
  /// Writers of reliable profiles: keep every sample until each reader acknowledged it (KEEP_ALL;
  /// write() waits up to 10 s when 5000 are unacknowledged) instead of the profile's keep-last
  /// depth. For a lockstep simulator whose recorder must lose nothing however far behind it is;
  /// history is not part of QoS matching, so peers see the same profile.
  bool keep_all = false;
};

eprosima::fastdds::dds::DataWriterQos writerQos(QosProfile p, const EndpointOptions& o = {});
eprosima::fastdds::dds::DataReaderQos readerQos(QosProfile p, const EndpointOptions& o = {});
eprosima::fastdds::dds::TopicQos topicQos(QosProfile p);

/// `/scan` -> `rt/scan`, `dock/detection` -> `rt/dock/detection`, `/ns/odom` -> `rt/ns/odom`.
/// Throws DdsError for an empty name, a trailing or doubled slash, or characters ROS 2 forbids.
std::string rosTopicName(const std::string& ros_name);

/// Log sink for the layer (stderr by default, one line per event, prefixed with the node name).
inline void logLine(const std::string& node, const std::string& level, const std::string& text) {
  berth::logLine(node, level, text);
}

/// Process-wide SIGINT/SIGTERM flag. install() once in main; components poll requested().
class ShutdownSignal {
 public:
  static void install();
  static bool requested();
  /// Sleeps up to `d`, returning early (true) when shutdown was requested.
  static bool waitFor(std::chrono::milliseconds d);
  static void request();
};

class Participant;
class GraphAnnouncer;  // graph.hpp

namespace detail {
struct EntityDeleter;

/// The generated PubSubType with a deserialize() that never throws: fastddsgen's code catches
/// only fastcdr's NotEnoughMemoryException, so a malformed sample (a bool byte other than 0/1,
/// a bad encapsulation) would let BadParamException escape into Fast DDS's receive thread and
/// terminate the process. Found by tests/fuzz/fuzz_cdr.cpp; a rejected sample is dropped.
template <class PubSub>
class CheckedTypeSupport : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSub::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }
};
class WriterListener : public eprosima::fastdds::dds::DataWriterListener {
 public:
  WriterListener(std::string node, std::string topic) : node_(std::move(node)), topic_(std::move(topic)) {}
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override;
  void on_offered_incompatible_qos(eprosima::fastdds::dds::DataWriter*,
                                   const eprosima::fastdds::dds::OfferedIncompatibleQosStatus& s) override;
  void on_offered_deadline_missed(eprosima::fastdds::dds::DataWriter*,
                                  const eprosima::fastdds::dds::OfferedDeadlineMissedStatus& s) override;
  std::atomic<int> matched{0};

 private:
  std::string node_, topic_;
};

class ReaderListenerBase : public eprosima::fastdds::dds::DataReaderListener {
 public:
  ReaderListenerBase(std::string node, std::string topic) : node_(std::move(node)), topic_(std::move(topic)) {}
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override;
  void on_requested_incompatible_qos(eprosima::fastdds::dds::DataReader*,
                                     const eprosima::fastdds::dds::RequestedIncompatibleQosStatus& s) override;
  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& s) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& s) override;
  std::atomic<int> matched{0};
  std::atomic<int> alive_writers{0};
  std::atomic<std::uint64_t> deadline_misses{0};

 protected:
  std::string node_, topic_;
};
}  // namespace detail

/// A typed DataWriter on one topic. Created by Participant::publisher<Msg>().
template <class Msg>
class Publisher {
 public:
  bool publish(const Msg& msg) { return writer_->write(const_cast<Msg*>(&msg)); }
  /// Number of matched readers.
  int matched() const { return listener_->matched.load(); }
  const std::string& topic() const { return topic_; }
  eprosima::fastdds::dds::DataWriter* raw() const { return writer_; }

 private:
  friend class Participant;
  Publisher(Participant* p, eprosima::fastdds::dds::DataWriter* w, std::unique_ptr<detail::WriterListener> l,
            std::string topic)
      : participant_(p), writer_(w), listener_(std::move(l)), topic_(std::move(topic)) {}
  Participant* participant_;
  eprosima::fastdds::dds::DataWriter* writer_;
  std::unique_ptr<detail::WriterListener> listener_;
  std::string topic_;

 public:
  ~Publisher();
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;
};

/// A typed DataReader whose samples are delivered to a callback on the DDS listener thread.
/// The callback must be cheap and thread-safe (push to a queue, update a latest value).
template <class Msg>
class Subscription {
 public:
  using Callback = std::function<void(const Msg&, const eprosima::fastdds::dds::SampleInfo&)>;
  int matched() const { return listener_->matched.load(); }
  int aliveWriters() const { return listener_->alive_writers.load(); }
  std::uint64_t deadlineMisses() const { return listener_->deadline_misses.load(); }
  const std::string& topic() const { return topic_; }
  eprosima::fastdds::dds::DataReader* raw() const { return reader_; }

  ~Subscription();
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;

 private:
  friend class Participant;
  class Listener : public detail::ReaderListenerBase {
   public:
    Listener(std::string node, std::string topic, Callback cb)
        : ReaderListenerBase(std::move(node), std::move(topic)), cb_(std::move(cb)) {}
    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      eprosima::fastdds::dds::SampleInfo info;
      while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
        if (info.valid_data) cb_(sample_, info);
      }
    }

   private:
    Callback cb_;
    Msg sample_;
  };
  Subscription(Participant* p, eprosima::fastdds::dds::DataReader* r, std::unique_ptr<Listener> l, std::string topic)
      : participant_(p), reader_(r), listener_(std::move(l)), topic_(std::move(topic)) {}
  Participant* participant_;
  eprosima::fastdds::dds::DataReader* reader_;
  std::unique_ptr<Listener> listener_;
  std::string topic_;
};

/// Which transports a participant uses. Fast DDS's builtin set (shared memory + UDPv4) is the
/// default. Fast DDS 2.9 alone would let a process restarted after a `kill -9` reuse the dead
/// one's shared-memory port and delete its segment, which running writers keep sending into:
/// matched, no data (eProsima/Fast-DDS#4728, fixed after 2.9). Berth therefore picks the
/// participant id itself, skipping ports that a live process still maps (shm_ports.hpp).
/// UDPv4 only is the other way round it, but on a loaded machine loopback UDP drops datagrams
/// of lockstep bursts, and KEEP_LAST 10 reliable writers then lose samples
/// (docs/reliability.md), so it is a choice, not the default.
enum class Transport {
  kFromEnv,  ///< BERTH_DDS_TRANSPORT: `shm` or unset (Fast DDS's builtin set), `udp` (UDPv4 only)
  kBuiltin,  ///< Fast DDS's builtin transports (UDPv4 + shared memory between local processes)
  kUdpOnly,  ///< UDPv4 only (loopback between local processes, the network between hosts)
};

struct ParticipantOptions {
  /// Extra participant properties (e.g. DDS-Security plugins), applied as given; they win over
  /// the ones taken from the environment.
  std::map<std::string, std::string> properties;
  /// DDS-Security from BERTH_SECURITY_DIR / BERTH_SECURITY_IDENTITY (security.hpp) when set.
  bool security_from_env = true;
  Transport transport = Transport::kFromEnv;
};

/// One DDS participant per component process, named after the ROS 2 node it stands for.
/// Owns the publisher, subscriber and topics; endpoints must be destroyed before it.
class Participant {
 public:
  Participant(int domain_id, std::string node_name, const ParticipantOptions& opts = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  template <class Msg>
  std::unique_ptr<Publisher<Msg>> publisher(const std::string& ros_topic, QosProfile profile,
                                            const EndpointOptions& o = {}) {
    using PubSub = typename TypeSupportFor<Msg>::type;
    const std::string name = rosTopicName(ros_topic);
    auto* topic = topicFor(name, new detail::CheckedTypeSupport<PubSub>(), profile);
    auto listener = std::make_unique<detail::WriterListener>(node_, ros_topic);
    auto* w = publisher_->create_datawriter(topic, writerQos(profile, o), listener.get(),
                                            eprosima::fastdds::dds::StatusMask::all());
    if (!w) throw DdsError(node_ + ": cannot create a DataWriter on " + name + " (QoS " + toString(profile) + ")");
    announceCreated(w);
    return std::unique_ptr<Publisher<Msg>>(new Publisher<Msg>(this, w, std::move(listener), ros_topic));
  }

  template <class Msg>
  std::unique_ptr<Subscription<Msg>> subscribe(const std::string& ros_topic, QosProfile profile,
                                               typename Subscription<Msg>::Callback cb,
                                               const EndpointOptions& o = {}) {
    using PubSub = typename TypeSupportFor<Msg>::type;
    const std::string name = rosTopicName(ros_topic);
    auto* topic = topicFor(name, new detail::CheckedTypeSupport<PubSub>(), profile);
    auto listener = std::make_unique<typename Subscription<Msg>::Listener>(node_, ros_topic, std::move(cb));
    auto* r = subscriber_->create_datareader(topic, readerQos(profile, o), listener.get(),
                                             eprosima::fastdds::dds::StatusMask::all());
    if (!r) throw DdsError(node_ + ": cannot create a DataReader on " + name + " (QoS " + toString(profile) + ")");
    announceCreated(r);
    return std::unique_ptr<Subscription<Msg>>(new Subscription<Msg>(this, r, std::move(listener), ros_topic));
  }

  /// Untyped endpoints for tools that carry serialized CDR as is (berth_record, berth_play).
  /// `type` (taking ownership) must carry the ROS 2 DDS type name; the QoS is used as given.
  /// Announced in the graph like typed endpoints; delete with deleteWriter/deleteReader.
  eprosima::fastdds::dds::DataWriter* createRawWriter(const std::string& ros_topic,
                                                      eprosima::fastdds::dds::TopicDataType* type,
                                                      const eprosima::fastdds::dds::DataWriterQos& qos,
                                                      QosProfile topic_profile);
  eprosima::fastdds::dds::DataReader* createRawReader(const std::string& ros_topic,
                                                      eprosima::fastdds::dds::TopicDataType* type,
                                                      const eprosima::fastdds::dds::DataReaderQos& qos,
                                                      QosProfile topic_profile,
                                                      eprosima::fastdds::dds::DataReaderListener* listener);

  const std::string& nodeName() const { return node_; }
  int domainId() const { return domain_id_; }
  /// The RTPS participant id (it selects the unicast ports), or -1 where Fast DDS chose it
  /// (UDP only). With shared memory Berth chooses it: see shm_ports.hpp.
  int participantId() const { return participant_id_; }
  eprosima::fastdds::dds::DomainParticipant* raw() const { return participant_; }
  void deleteWriter(eprosima::fastdds::dds::DataWriter* w);
  void deleteReader(eprosima::fastdds::dds::DataReader* r);
  /// The node's entry in `ros_discovery_info` (republished on every endpoint change).
  const GraphAnnouncer& graph() const { return *graph_; }

 private:
  void announceCreated(eprosima::fastdds::dds::DataWriter* w);
  void announceCreated(eprosima::fastdds::dds::DataReader* r);
  eprosima::fastdds::dds::Topic* topicFor(const std::string& name, eprosima::fastdds::dds::TopicDataType* type,
                                          QosProfile profile);
  std::string node_;
  int domain_id_;
  int participant_id_ = -1;
  std::mutex mutex_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, eprosima::fastdds::dds::TypeSupport> types_;
  std::unique_ptr<GraphAnnouncer> graph_;
};

template <class Msg>
Publisher<Msg>::~Publisher() {
  participant_->deleteWriter(writer_);
}
template <class Msg>
Subscription<Msg>::~Subscription() {
  participant_->deleteReader(reader_);
}

/// Converts seconds of sim time to builtin_interfaces/Time (floor to whole nanoseconds).
builtin_interfaces::msg::Time toTimeMsg(double seconds);
double fromTimeMsg(const builtin_interfaces::msg::Time& t);

}  // namespace berth::dds
