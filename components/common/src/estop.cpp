// EstopSubscription (estop.hpp): two readers of /estop, one state.
#include "berth/common/estop.hpp"

#include "berth/common/diagnostics.hpp"

namespace berth::dds {

namespace fdds = eprosima::fastdds::dds;

class EstopSubscription::Listener : public detail::ReaderListenerBase {
 public:
  Listener(EstopSubscription& owner, std::string node, bool latched)
      : ReaderListenerBase(std::move(node), kEstopTopic), owner_(owner), latched_(latched) {}
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) owner_.apply(sample_.data(), info);
    }
  }
  void on_requested_incompatible_qos(fdds::DataReader* r, const fdds::RequestedIncompatibleQosStatus& s) override {
    // A volatile or best-effort writer: the other reader takes its samples; nothing is lost.
    if (!latched_) ReaderListenerBase::on_requested_incompatible_qos(r, s);
  }

 private:
  EstopSubscription& owner_;
  bool latched_;
  std_msgs::msg::Bool sample_;
};

EstopSubscription::EstopSubscription(Participant& p, std::function<void(bool)> on_change)
    : part_(p), on_change_(std::move(on_change)) {
  using Type = detail::CheckedTypeSupport<std_msgs::msg::BoolPubSubType>;
  latched_listener_ = std::make_unique<Listener>(*this, p.nodeName(), true);
  volatile_listener_ = std::make_unique<Listener>(*this, p.nodeName(), false);
  latched_ = p.createRawReader(kEstopTopic, new Type(), readerQos(QosProfile::kLatched, readerOptions()),
                               QosProfile::kLatched, latched_listener_.get());
  volatile_ = p.createRawReader(kEstopTopic, new Type(), readerQos(QosProfile::kSensorData, readerOptions()),
                                QosProfile::kLatched, volatile_listener_.get());
}

EstopSubscription::~EstopSubscription() {
  // The readers first: their listeners call apply(), which uses the other members.
  part_.deleteReader(latched_);
  part_.deleteReader(volatile_);
}

int EstopSubscription::matched() const { return latched_listener_->matched.load() + volatile_listener_->matched.load(); }

void EstopSubscription::apply(bool data, const fdds::SampleInfo& info) {
  // Under the lock, on_change included: two readers' threads report the changes in their order.
  std::lock_guard<std::mutex> l(m_);
  // The same sample through the other reader, or an older one it still held: already applied.
  const auto& id = info.sample_identity;
  auto it = last_seq_.find(id.writer_guid());
  if (it != last_seq_.end() && id.sequence_number() <= it->second) return;
  last_seq_[id.writer_guid()] = id.sequence_number();
  samples_.fetch_add(1);
  if (engaged_.exchange(data, std::memory_order_acq_rel) == data) return;
  if (data) engagements_.fetch_add(1);
  if (on_change_) on_change_(data);
}

}  // namespace berth::dds
