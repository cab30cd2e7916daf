// berth_play: republishes a rosbag2 bag (MCAP or sqlite3, told by metadata.yaml; from berth_record
// or ros2 bag record) with its original timing, or as fast as possible with --fast, so the
// perception and the controller can be re-run on recorded data (--topics
// /scan,/odom,/clock,/tf,/tf_static leaves their outputs out). Samples go back on the wire byte
// for byte; each topic's QoS is the one the bag says its publishers offered.
#include "berth/core/component.hpp"
#include "berth/common/dds.hpp"
#include "berth/record/bag.hpp"
#include "berth/record/raw_cdr.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

namespace bd = berth::dds;
namespace br = berth::record;
namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kNode = "berth_play";

bd::QosProfile profileOf(const br::OfferedQos& q) {
  if (!q.reliable) return bd::QosProfile::kSensorData;
  return q.transient_local ? bd::QosProfile::kLatched : bd::QosProfile::kDefault;
}

std::set<std::string> topicList(const std::string& s) {
  std::set<std::string> out;
  std::stringstream in(s);
  std::string t;
  while (std::getline(in, t, ',')) {
    if (!t.empty()) out.insert(t);
  }
  return out;
}

using Writers = std::map<std::int64_t, fdds::DataWriter*>;

// One raw writer per cdr topic of the bag (of `only`, when given), with the QoS its publishers
// offered; warns about each topic of `only` that the bag lacks.
Writers createWriters(bd::Participant& part, const br::BagReader& bag, const std::set<std::string>& only) {
  Writers writers;
  for (const auto& t : bag.topics()) {
    if (!only.empty() && !only.count(t.name)) continue;
    if (t.serialization_format != "cdr") {
      bd::logLine(kNode, "WARN", t.name + ": serialization '" + t.serialization_format + "' is not cdr; skipped");
      continue;
    }
    const auto offered = br::parseOfferedQosYaml(t.offered_qos_profiles);
    const auto profile = profileOf(offered);
    auto qos = bd::writerQos(profile);
    qos.history().depth = offered.depth;
    // --fast must not overrun a reliable subscriber: keep every sample until it is acknowledged.
    if (offered.reliable && !offered.transient_local) qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5, 0);
    writers[t.id] = part.createRawWriter(t.name, new br::RawCdrType(br::ddsTypeName(t.type)), qos, profile);
  }
  for (const auto& name : only) {
    bool found = false;
    for (const auto& t : bag.topics()) found = found || t.name == name;
    if (!found) bd::logLine(kNode, "WARN", "--topics: " + name + " is not in the bag");
  }
  return writers;
}

// Gives subscribers up to wait_s to match, so the first samples are not sent into the void.
void waitForSubscribers(const Writers& writers, double wait_s) {
  const auto wait_end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s));
  while (Clock::now() < wait_end && !bd::ShutdownSignal::requested()) {
    bool all = true;
    for (const auto& [id, w] : writers) {
      fdds::PublicationMatchedStatus st;
      w->get_publication_matched_status(st);
      all = all && st.current_count > 0;
    }
    if (all) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// Writes every message of a played topic, with the recorded timing unless `fast`; returns how
// many were written (a shutdown signal stops early).
std::uint64_t playMessages(const std::vector<br::BagMessage>& messages, const Writers& writers, bool fast) {
  std::uint64_t played = 0;
  const auto start = Clock::now();
  const std::int64_t t0 = messages.empty() ? 0 : messages.front().timestamp_ns;
  for (const auto& m : messages) {
    auto it = writers.find(m.topic_id);
    if (it == writers.end()) continue;
    if (!fast) {
      const auto due = start + std::chrono::nanoseconds(m.timestamp_ns - t0);
      const auto now = Clock::now();
      if (due > now && bd::ShutdownSignal::waitFor(std::chrono::duration_cast<std::chrono::milliseconds>(due - now))) {
        break;
      }
      std::this_thread::sleep_until(due);  // the sub-millisecond rest
    }
    if (bd::ShutdownSignal::requested()) break;
    br::RawCdrSample s{m.data};
    if (!it->second->write(&s)) bd::logLine(kNode, "WARN", "write failed on " + it->second->get_topic()->get_name());
    ++played;
  }
  return played;
}

// Every reliable sample reaches the matched subscribers before the writers go (with --fast a
// burst can overflow a UDP receive buffer; the repairs take a few heartbeats).
void waitForAcknowledgments(const Writers& writers, double wait_s) {
  const eprosima::fastrtps::Duration_t ack_wait(static_cast<std::int32_t>(std::clamp(wait_s, 2.0, 3600.0)), 0);
  for (const auto& [id, w] : writers) {
    if (w->wait_for_acknowledgments(ack_wait) != ReturnCode_t::RETCODE_OK) {
      bd::logLine(kNode, "WARN", "not every sample of " + w->get_topic()->get_name() + " was acknowledged within " +
                                     std::to_string(ack_wait.seconds) + " s");
    }
  }
}

int run(berth::ComponentContext& ctx) {
  auto& cl = ctx.commandLine();
  const auto dir = cl.value("--bag");
  if (!dir) throw berth::cli::UsageError("--bag DIR is required");
  const int domain = berth::cli::resolveDomainId(cl);
  const bool fast = cl.has("--fast");
  const double wait_s = cl.number("--wait-s").value_or(2.0);
  const std::set<std::string> only = cl.value("--topics") ? topicList(*cl.value("--topics")) : std::set<std::string>{};
  bd::ShutdownSignal::install();

  br::BagReader bag(*dir);
  bd::Participant part(domain, kNode);
  const Writers writers = createWriters(part, bag, only);
  const auto messages = bag.messages();
  bd::logLine(kNode, "INFO", "ready: " + std::to_string(messages.size()) + " messages on " +
                                 std::to_string(writers.size()) + " topics from " + *dir);
  waitForSubscribers(writers, wait_s);
  const std::uint64_t played = playMessages(messages, writers, fast);
  waitForAcknowledgments(writers, wait_s);
  bd::logLine(kNode, "INFO", "played " + std::to_string(played) + " messages");
  for (const auto& [id, w] : writers) part.deleteWriter(w);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return berth::runComponent(
      argc, argv,
      {kNode,
       "Republishes a rosbag2 bag (MCAP or sqlite3 storage) with its original timing, or as fast as possible "
       "(--fast).",
       false},
      [](berth::cli::CommandLine& cl) {
        cl.addOption("--bag", "DIR", "bag folder (with metadata.yaml)");
        cl.addOption("--domain", "N", "DDS domain id (default: ROS_DOMAIN_ID, else 0)");
        cl.addSwitch("--fast", "publish as fast as possible instead of with the recorded timing");
        cl.addOption("--topics", "T1,T2", "play only these topics (default: all)");
        cl.addOption("--wait-s", "S", "wait up to S seconds for every topic to have a subscriber (default 2)");
      },
      run);
}
