// berth_play: republishes a rosbag2 bag (MCAP or sqlite3, told by metadata.yaml; from berth_record
// or ros2 bag record) with its original timing (x --rate), with the timing of the bag's /clock
// (--pace-by-clock: a lockstep run, recorded faster than real time, plays at its simulated pace),
// or as fast as possible with --fast, so the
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
#include <optional>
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

// Gives subscribers up to wait_s to match (then 0.5 s to settle), so the first samples are not
// sent into the void.
void waitForSubscribers(const Writers& writers, double wait_s) {
  const auto wait_end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s));
  while (Clock::now() < wait_end && !bd::ShutdownSignal::requested()) {
    bool all = true;
    for (const auto& [id, w] : writers) {
      fdds::PublicationMatchedStatus st;
      w->get_publication_matched_status(st);
      all = all && st.current_count > 0;
    }
    if (all) {
      // The writer has matched the reader; the reader may still be matching the writer (its side
      // of the discovery), and a best-effort reader drops samples of a writer it does not know
      // yet: the first scans would be lost. A short settle, as berth_sim waits at its start.
      bd::ShutdownSignal::waitFor(std::chrono::milliseconds(500));
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

enum class Pace { kFast, kReceiveTime, kClock };

// rosgraph_msgs/Clock's time in ns from its CDR bytes (4-byte encapsulation, int32 sec, uint32
// nanosec, little or big endian as the header says); nullopt when too short.
std::optional<std::int64_t> clockNs(const std::vector<std::uint8_t>& d) {
  if (d.size() < 12) return std::nullopt;
  const bool little = d[1] == 0x01 || d[1] == 0x03;
  auto u32 = [&](std::size_t o) {
    return little ? std::uint32_t(d[o]) | std::uint32_t(d[o + 1]) << 8 | std::uint32_t(d[o + 2]) << 16 |
                        std::uint32_t(d[o + 3]) << 24
                  : std::uint32_t(d[o + 3]) | std::uint32_t(d[o + 2]) << 8 | std::uint32_t(d[o + 1]) << 16 |
                        std::uint32_t(d[o]) << 24;
  };
  return std::int64_t(static_cast<std::int32_t>(u32(4))) * 1000000000 + std::int64_t(u32(8));
}

// When each message is due, in ns after the first: its receive time, or (kClock) the newest /clock
// time at or before it in bag order, both divided by `rate`.
std::vector<std::int64_t> dueTimes(const std::vector<br::BagMessage>& messages, Pace pace, double rate,
                                   std::optional<std::int64_t> clock_topic) {
  std::vector<std::int64_t> due(messages.size(), 0);
  if (pace == Pace::kFast || messages.empty()) return due;
  std::optional<std::int64_t> clock0, clock_now;
  const std::int64_t t0 = messages.front().timestamp_ns;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    std::int64_t offset = messages[i].timestamp_ns - t0;
    if (pace == Pace::kClock) {
      if (messages[i].topic_id == clock_topic) {
        if (const auto c = clockNs(messages[i].data)) {
          if (!clock0 || *c < *clock0) clock0 = *c;  // time going back (a new episode) restarts the pace
          clock_now = std::max(*c, clock_now.value_or(*c));
        }
      }
      offset = clock_now ? *clock_now - *clock0 : 0;
    }
    due[i] = static_cast<std::int64_t>(static_cast<double>(offset) / rate);
    if (i > 0) due[i] = std::max(due[i], due[i - 1]);
  }
  return due;
}

// Writes every message of a played topic at its due time (dueTimes); returns how many were
// written (a shutdown signal stops early).
std::uint64_t playMessages(const std::vector<br::BagMessage>& messages, const std::vector<std::int64_t>& due_ns,
                           const Writers& writers, bool fast) {
  std::uint64_t played = 0;
  const auto start = Clock::now();
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const auto& m = messages[i];
    auto it = writers.find(m.topic_id);
    if (it == writers.end()) continue;
    if (!fast) {
      const auto due = start + std::chrono::nanoseconds(due_ns[i]);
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
  const bool by_clock = cl.has("--pace-by-clock");
  if (fast && by_clock) throw berth::cli::UsageError("--fast and --pace-by-clock: give one of them");
  const double rate = cl.number("--rate").value_or(1.0);
  if (!(rate > 0.0 && rate <= 1000.0)) throw berth::cli::UsageError("--rate: expected a number in (0, 1000]");
  if (fast && cl.has("--rate")) throw berth::cli::UsageError("--rate: not with --fast");
  const double wait_s = cl.number("--wait-s").value_or(2.0);
  const std::set<std::string> only = cl.value("--topics") ? topicList(*cl.value("--topics")) : std::set<std::string>{};
  bd::ShutdownSignal::install();

  br::BagReader bag(*dir);
  bd::Participant part(domain, kNode);
  const Writers writers = createWriters(part, bag, only);
  const auto messages = bag.messages();
  std::optional<std::int64_t> clock_topic;
  for (const auto& t : bag.topics()) {
    if (t.name == "/clock" && t.type == "rosgraph_msgs/msg/Clock") clock_topic = t.id;
  }
  if (by_clock && !clock_topic) {
    throw berth::cli::UsageError("--pace-by-clock: the bag " + *dir + " has no /clock topic of rosgraph_msgs/msg/Clock");
  }
  const Pace pace = fast ? Pace::kFast : by_clock ? Pace::kClock : Pace::kReceiveTime;
  const auto due_ns = dueTimes(messages, pace, rate, clock_topic);
  bd::logLine(kNode, "INFO", "ready: " + std::to_string(messages.size()) + " messages on " +
                                 std::to_string(writers.size()) + " topics from " + *dir);
  waitForSubscribers(writers, wait_s);
  const std::uint64_t played = playMessages(messages, due_ns, writers, fast);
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
        cl.addOption("--rate", "R", "play R times as fast as recorded (default 1)");
        cl.addSwitch("--pace-by-clock",
                     "time the playback by the bag's /clock (sim time) instead of the receive times: a lockstep "
                     "run's bag plays at its simulated pace");
        cl.addOption("--topics", "T1,T2", "play only these topics (default: all)");
        cl.addOption("--wait-s", "S", "wait up to S seconds for every topic to have a subscriber (default 2)");
      },
      run);
}
