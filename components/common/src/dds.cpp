#include "berth/common/dds.hpp"

#include "berth/common/graph.hpp"
#include "berth/common/security.hpp"
#include "berth/common/shm_ports.hpp"

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <condition_variable>
#include <csignal>
#include <iostream>
#include <optional>
#include <thread>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace berth::dds {

namespace fdds = eprosima::fastdds::dds;

const char* toString(QosProfile p) {
  switch (p) {
    case QosProfile::kDefault: return "default (reliable, volatile, keep_last 10)";
    case QosProfile::kSensorData: return "sensor_data (best_effort, volatile, keep_last 5)";
    case QosProfile::kLatched: return "latched (reliable, transient_local, keep_last 1)";
    case QosProfile::kClock: return "clock (best_effort, volatile, keep_last 1)";
  }
  return "?";
}

namespace {

struct ProfilePolicies {
  fdds::ReliabilityQosPolicyKind reliability;
  fdds::DurabilityQosPolicyKind durability;
  int depth;
};

ProfilePolicies policies(QosProfile p) {
  switch (p) {
    case QosProfile::kDefault: return {fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 10};
    case QosProfile::kSensorData: return {fdds::BEST_EFFORT_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 5};
    case QosProfile::kLatched: return {fdds::RELIABLE_RELIABILITY_QOS, fdds::TRANSIENT_LOCAL_DURABILITY_QOS, 1};
    case QosProfile::kClock: return {fdds::BEST_EFFORT_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 1};
  }
  return {fdds::RELIABLE_RELIABILITY_QOS, fdds::VOLATILE_DURABILITY_QOS, 10};
}

eprosima::fastrtps::Duration_t toDuration(std::chrono::nanoseconds d) {
  if (d.count() <= 0) return eprosima::fastrtps::c_TimeInfinite;
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(d);
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(s.count()),
                                        static_cast<uint32_t>((d - s).count()));
}

// Every policy ROS 2 (rmw_fastrtps) sets, set here explicitly; the rest at DDS spec defaults.
template <class Qos>
void applyCommon(Qos& q, QosProfile p, const EndpointOptions& o) {
  const auto pol = policies(p);
  q.reliability().kind = pol.reliability;
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100000000);
  q.durability().kind = pol.durability;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = pol.depth;
  q.deadline().period = toDuration(o.deadline);
  q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = toDuration(o.liveliness_lease);
  if (o.liveliness_lease.count() > 0) {
    q.liveliness().announcement_period = toDuration(o.liveliness_lease / 3);
  }
  q.ownership().kind = fdds::SHARED_OWNERSHIP_QOS;
  q.destination_order().kind = fdds::BY_RECEPTION_TIMESTAMP_DESTINATIONORDER_QOS;
  q.resource_limits().max_samples = 5000;
  q.resource_limits().max_instances = 10;
  q.resource_limits().max_samples_per_instance = 5000;
  q.resource_limits().allocated_samples = pol.depth;
  // Unbounded sequences (LaserScan.ranges): reallocate instead of fixed-size preallocation.
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  // Data sharing is a Fast DDS extension that ROS 2 peers of other vendors lack.
  q.data_sharing().off();
}

}  // namespace

fdds::DataWriterQos writerQos(QosProfile p, const EndpointOptions& o) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  applyCommon(q, p, o);
  q.lifespan().duration = eprosima::fastrtps::c_TimeInfinite;
  q.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  // A reliable sample lost on the wire (a full UDP receive buffer under load) is repaired after
  // the next heartbeat. Fast DDS's default period is 3 s: longer than a lockstep answer may take
  // (lockstep.timeout_s, 2 s) and 30 control steps. 100 ms keeps repairs inside one step.
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100000000);
  if (o.keep_all && q.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS) {
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(10, 0);
  }
  return q;
}

fdds::DataReaderQos readerQos(QosProfile p, const EndpointOptions& o) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  applyCommon(q, p, o);
  q.lifespan().duration = eprosima::fastrtps::c_TimeInfinite;
  return q;
}

fdds::TopicQos topicQos(QosProfile p) {
  fdds::TopicQos q = fdds::TOPIC_QOS_DEFAULT;
  const auto pol = policies(p);
  q.reliability().kind = pol.reliability;
  q.durability().kind = pol.durability;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = pol.depth;
  return q;
}

std::string rosTopicName(const std::string& ros_name) {
  std::string n = ros_name;
  if (!n.empty() && n.front() == '/') n.erase(0, 1);
  if (n.empty()) throw DdsError("topic name '" + ros_name + "': expected a non-empty ROS 2 name like /scan");
  if (n.back() == '/' || n.find("//") != std::string::npos) {
    throw DdsError("topic name '" + ros_name + "': empty namespace token");
  }
  for (char c : n) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/')) {
      throw DdsError("topic name '" + ros_name + "': only [A-Za-z0-9_/] allowed");
    }
  }
  if (std::isdigit(static_cast<unsigned char>(n.front()))) {
    throw DdsError("topic name '" + ros_name + "': must not start with a digit");
  }
  return "rt/" + n;
}


// ---- shutdown ----------------------------------------------------------------------------
namespace {
std::atomic<bool> g_shutdown{false};
std::mutex g_shutdown_mutex;
std::condition_variable g_shutdown_cv;
extern "C" void onSignal(int) { g_shutdown.store(true); }
}  // namespace

void ShutdownSignal::install() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}
bool ShutdownSignal::requested() { return g_shutdown.load(); }
void ShutdownSignal::request() {
  g_shutdown.store(true);
  g_shutdown_cv.notify_all();
}
bool ShutdownSignal::waitFor(std::chrono::milliseconds d) {
  // Signal handlers cannot notify a condition variable safely: poll in short slices.
  const auto end = std::chrono::steady_clock::now() + d;
  while (!g_shutdown.load()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= end) return false;
    std::unique_lock<std::mutex> lock(g_shutdown_mutex);
    g_shutdown_cv.wait_for(lock, std::min<std::chrono::steady_clock::duration>(end - now, std::chrono::milliseconds(20)));
  }
  return true;
}

// ---- listeners ---------------------------------------------------------------------------
namespace detail {

namespace {
std::string policyName(fdds::QosPolicyId_t id) {
  switch (id) {
    case fdds::RELIABILITY_QOS_POLICY_ID: return "RELIABILITY";
    case fdds::DURABILITY_QOS_POLICY_ID: return "DURABILITY";
    case fdds::DEADLINE_QOS_POLICY_ID: return "DEADLINE";
    case fdds::LIVELINESS_QOS_POLICY_ID: return "LIVELINESS";
    case fdds::OWNERSHIP_QOS_POLICY_ID: return "OWNERSHIP";
    case fdds::DESTINATIONORDER_QOS_POLICY_ID: return "DESTINATION_ORDER";
    default: return "policy #" + std::to_string(static_cast<int>(id));
  }
}
}  // namespace

void WriterListener::on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) {
  matched.store(s.current_count);
}
void WriterListener::on_offered_incompatible_qos(fdds::DataWriter*, const fdds::OfferedIncompatibleQosStatus& s) {
  logLine(node_, "WARN",
          "publisher on " + topic_ + ": a subscriber requested incompatible QoS (" + policyName(s.last_policy_id) +
              "); it will not receive data");
}
void WriterListener::on_offered_deadline_missed(fdds::DataWriter*, const fdds::OfferedDeadlineMissedStatus&) {}

void ReaderListenerBase::on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) {
  matched.store(s.current_count);
}
void ReaderListenerBase::on_requested_incompatible_qos(fdds::DataReader*,
                                                       const fdds::RequestedIncompatibleQosStatus& s) {
  logLine(node_, "WARN",
          "subscription on " + topic_ + ": a publisher offers incompatible QoS (" + policyName(s.last_policy_id) +
              "); no data will be received from it");
}
void ReaderListenerBase::on_requested_deadline_missed(fdds::DataReader*, const fdds::RequestedDeadlineMissedStatus&) {
  deadline_misses.fetch_add(1);
}
void ReaderListenerBase::on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) {
  alive_writers.store(s.alive_count);
}

}  // namespace detail

// ---- participant -------------------------------------------------------------------------
namespace {
/// An exclusive flock on /dev/shm/berth_participant_ids_<domain>.lock while a participant id is
/// chosen and the participant created; nothing when the file cannot be opened (no /dev/shm).
class ShmIdLock {
 public:
  explicit ShmIdLock(int domain) {
    const std::string path = "/dev/shm/berth_participant_ids_" + std::to_string(domain) + ".lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd_ < 0) fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);  // another user's file: flock works read-only
    if (fd_ >= 0 && ::flock(fd_, LOCK_EX) != 0) close();
  }
  ~ShmIdLock() { close(); }
  ShmIdLock(const ShmIdLock&) = delete;
  ShmIdLock& operator=(const ShmIdLock&) = delete;

 private:
  void close() {
    if (fd_ >= 0) ::close(fd_);  // closing drops the lock
    fd_ = -1;
  }
  int fd_ = -1;
};
}  // namespace

Participant::Participant(int domain_id, std::string node_name, const ParticipantOptions& opts)
    : node_(std::move(node_name)), domain_id_(domain_id) {
  if (domain_id < 0 || domain_id > 232) {
    throw DdsError(node_ + ": domain id " + std::to_string(domain_id) + " out of range: expected 0..232");
  }
  fdds::DomainParticipantQos q = fdds::PARTICIPANT_QOS_DEFAULT;
  q.name(node_);
  const std::string enclave = "enclave=/;";
  q.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(enclave.begin(), enclave.end()));
  std::map<std::string, std::string> props;
  if (opts.security_from_env) {
    if (const auto sec = security::configFromEnv(node_)) {
      try {
        props = security::participantProperties(*sec);
      } catch (const security::SecurityError& e) {
        throw DdsError(node_ + ": " + e.what());
      }
      logLine(node_, "INFO",
              "DDS-Security on: PKI-DH authentication, AES-GCM-GMAC crypto, access control as '" + sec->identity +
                  "' (" + sec->dir + ")");
    }
  }
  for (const auto& [k, v] : opts.properties) props[k] = v;
  for (const auto& [k, v] : props) q.properties().properties().emplace_back(k, v);
  Transport transport = opts.transport;
  if (transport == Transport::kFromEnv) {
    const char* env = std::getenv("BERTH_DDS_TRANSPORT");
    const std::string t = env ? env : "";
    if (t == "udp") {
      transport = Transport::kUdpOnly;
    } else if (t.empty() || t == "shm" || t == "builtin") {
      transport = Transport::kBuiltin;
    } else {
      throw DdsError(node_ + ": BERTH_DDS_TRANSPORT='" + t + "': expected shm (the default) or udp");
    }
  }
  if (transport == Transport::kUdpOnly) {
    q.transport().use_builtin_transports = false;
    q.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  }
  // With shared memory on, never take a participant id whose ports a live process still maps
  // (a process restarted after kill -9 would otherwise get the dead one's ports: shm_ports.hpp).
  // Berth processes on one domain choose one at a time, each holding a lock on a file in
  // /dev/shm until its participant (hence its ports) exists.
  std::optional<ShmIdLock> id_lock;
  if (transport == Transport::kBuiltin) {
    id_lock.emplace(domain_id);
    participant_id_ = firstParticipantIdWithUnusedPorts(domain_id, shmPortsMappedByLiveProcesses());
    q.wire_protocol().participant_id = participant_id_;
  }
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(domain_id, q);
  id_lock.reset();
  if (!participant_) {
    throw DdsError(node_ + ": cannot create a DDS participant on domain " + std::to_string(domain_id) +
                   (props.count("dds.sec.auth.plugin") ? " (DDS-Security: check the certificates, governance and permissions)" : ""));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    throw DdsError(node_ + ": cannot create the DDS publisher/subscriber");
  }
  try {
    graph_ = std::make_unique<GraphAnnouncer>(participant_, publisher_, node_);
  } catch (...) {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    throw;
  }
}

Participant::~Participant() {
  // Endpoints are owned by Publisher/Subscription objects, which must be gone by now; delete
  // whatever is left in reverse order of creation.
  graph_.reset();
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Participant::topicFor(const std::string& name, fdds::TopicDataType* type, QosProfile profile) {
  std::lock_guard<std::mutex> lock(mutex_);
  fdds::TypeSupport ts(type);
  const std::string type_name = ts.get_type_name();
  if (!types_.count(type_name)) {
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw DdsError(node_ + ": cannot register type " + type_name);
    }
    types_.emplace(type_name, ts);
  }
  if (auto it = topics_.find(name); it != topics_.end()) {
    if (it->second->get_type_name() != type_name) {
      throw DdsError(node_ + ": topic " + name + " already used with type " + it->second->get_type_name());
    }
    return it->second;
  }
  auto* t = participant_->create_topic(name, type_name, topicQos(profile));
  if (!t) throw DdsError(node_ + ": cannot create topic " + name + " of type " + type_name);
  topics_.emplace(name, t);
  return t;
}

void Participant::deleteWriter(fdds::DataWriter* w) {
  if (!w) return;
  graph_->removeWriter(w->guid());
  publisher_->delete_datawriter(w);
}
void Participant::deleteReader(fdds::DataReader* r) {
  if (!r) return;
  graph_->removeReader(r->guid());
  subscriber_->delete_datareader(r);
}
fdds::DataWriter* Participant::createRawWriter(const std::string& ros_topic, fdds::TopicDataType* type,
                                              const fdds::DataWriterQos& qos, QosProfile topic_profile) {
  const std::string name = rosTopicName(ros_topic);
  auto* topic = topicFor(name, type, topic_profile);
  auto* w = publisher_->create_datawriter(topic, qos);
  if (!w) throw DdsError(node_ + ": cannot create a DataWriter on " + name);
  announceCreated(w);
  return w;
}
fdds::DataReader* Participant::createRawReader(const std::string& ros_topic, fdds::TopicDataType* type,
                                              const fdds::DataReaderQos& qos, QosProfile topic_profile,
                                              fdds::DataReaderListener* listener) {
  const std::string name = rosTopicName(ros_topic);
  auto* topic = topicFor(name, type, topic_profile);
  auto* r = subscriber_->create_datareader(topic, qos, listener, fdds::StatusMask::all());
  if (!r) throw DdsError(node_ + ": cannot create a DataReader on " + name);
  announceCreated(r);
  return r;
}
void Participant::announceCreated(fdds::DataWriter* w) { graph_->addWriter(w->guid()); }
void Participant::announceCreated(fdds::DataReader* r) { graph_->addReader(r->guid()); }

builtin_interfaces::msg::Time toTimeMsg(double seconds) {
  builtin_interfaces::msg::Time t;
  const double whole = std::floor(seconds);
  auto ns = static_cast<std::int64_t>(std::llround((seconds - whole) * 1e9));
  auto sec = static_cast<std::int64_t>(whole);
  if (ns >= 1000000000) {
    ns -= 1000000000;
    ++sec;
  }
  t.sec(static_cast<int32_t>(sec));
  t.nanosec(static_cast<uint32_t>(ns));
  return t;
}

double fromTimeMsg(const builtin_interfaces::msg::Time& t) { return t.sec() + 1e-9 * t.nanosec(); }

}  // namespace berth::dds
