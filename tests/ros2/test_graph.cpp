// The ROS 2 graph: every Berth participant publishes one `ros_discovery_info` sample (Jazzy
// rmw_dds_common layout) naming its node and the GIDs of its real DataWriters/DataReaders, and
// republishes it when an endpoint comes or goes. Checked in-process and against berth_sim.
#include "graph_observer.hpp"
#include "process_harness.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

using namespace berth::testing;
using namespace std::chrono_literals;
namespace bd = berth::dds;

namespace {

std::set<GidBytes> gidSet(const std::vector<rmw_dds_common::msg::Gid>& v) {
  std::set<GidBytes> s;
  for (const auto& g : v) s.insert(g.data());
  return s;
}

// Independent decoder of the Jazzy wire layout (XCDR1, little endian): proves Gid is 16 bytes
// and the field order, whatever fastddsgen generated.
struct WireNode {
  std::string ns, name;
  std::vector<GidBytes> readers, writers;
};
struct WireInfo {
  GidBytes gid{};
  std::vector<WireNode> nodes;
};
class CdrReader {
 public:
  explicit CdrReader(std::vector<std::uint8_t> b) : b_(std::move(b)) {}
  std::uint32_t u32() {
    align(4);
    need(4);
    std::uint32_t v;
    std::memcpy(&v, &b_[pos_], 4);
    pos_ += 4;
    return v;
  }
  GidBytes gid() {
    need(16);
    GidBytes g;
    std::memcpy(g.data(), &b_[pos_], 16);
    pos_ += 16;
    return g;
  }
  std::string str() {
    const auto n = u32();
    need(n);
    if (n == 0 || b_[pos_ + n - 1] != 0) throw std::runtime_error("string not NUL-terminated");
    std::string s(reinterpret_cast<const char*>(&b_[pos_]), n - 1);
    pos_ += n;
    return s;
  }
  std::size_t remaining() const { return b_.size() - pos_; }

 private:
  void align(std::size_t a) { pos_ = 4 + ((pos_ - 4 + a - 1) / a) * a; }  // from after the header
  void need(std::size_t n) {
    if (pos_ + n > b_.size()) throw std::runtime_error("truncated CDR");
  }
  std::vector<std::uint8_t> b_;
  std::size_t pos_ = 4;
};

WireInfo decodeWire(rmw_dds_common::msg::ParticipantEntitiesInfo sample) {
  rmw_dds_common::msg::ParticipantEntitiesInfoPubSubType t;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(t.getSerializedSizeProvider(&sample)());
  if (!t.serialize(&sample, &payload)) throw std::runtime_error("serialize failed");
  std::vector<std::uint8_t> bytes(payload.data, payload.data + payload.length);
  if (bytes.size() < 4 || bytes[0] != 0x00 || bytes[1] != 0x01) throw std::runtime_error("not CDR_LE");
  CdrReader r(bytes);
  WireInfo w;
  w.gid = r.gid();
  const auto n = r.u32();
  for (std::uint32_t i = 0; i < n; ++i) {
    WireNode node;
    node.ns = r.str();
    node.name = r.str();
    for (auto k = r.u32(); k > 0; --k) node.readers.push_back(r.gid());
    for (auto k = r.u32(); k > 0; --k) node.writers.push_back(r.gid());
    w.nodes.push_back(node);
  }
  if (r.remaining() > 3) throw std::runtime_error("trailing bytes");
  return w;
}

}  // namespace

TEST(Ros2Graph, SampleNamesNodeAndRealEndpointGids) {
  DomainLease domain;
  GraphObserver observer(domain.id());
  EXPECT_EQ(observer.typeName(), "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");

  bd::Participant node(domain.id(), "graph_probe");
  auto odom = node.publisher<nav_msgs::msg::Odometry>("/odom", bd::QosProfile::kDefault);
  auto scan = node.publisher<sensor_msgs::msg::LaserScan>("/scan", bd::QosProfile::kSensorData);
  auto cmd = node.subscribe<berth_msgs::msg::ThrustCommand>("/cmd_thrust", bd::QosProfile::kDefault,
                                                            [](const auto&, const auto&) {});
  const GidBytes participant_gid = gidOf(node.raw()->guid());
  // ENTITYID_RTPSParticipant.
  EXPECT_EQ(participant_gid[12], 0x00);
  EXPECT_EQ(participant_gid[15], 0xc1);
  const std::set<GidBytes> writers = {gidOf(odom->raw()->guid()), gidOf(scan->raw()->guid())};
  const std::set<GidBytes> readers = {gidOf(cmd->raw()->guid())};

  auto got = observer.waitFor(
      [&](const auto& s) {
        return s.gid().data() == participant_gid && s.node_entities_info_seq().size() == 1 &&
               gidSet(s.node_entities_info_seq()[0].writer_gid_seq()) == writers &&
               gidSet(s.node_entities_info_seq()[0].reader_gid_seq()) == readers;
      },
      10s);
  ASSERT_TRUE(got.has_value()) << "no ros_discovery_info sample listing the probe's 2 writers and 1 reader";
  const auto& n = got->node_entities_info_seq()[0];
  EXPECT_EQ(n.node_namespace(), "/");
  EXPECT_EQ(n.node_name(), "graph_probe");

  const WireInfo wire = decodeWire(*got);
  EXPECT_EQ(wire.gid, participant_gid);
  ASSERT_EQ(wire.nodes.size(), 1u);
  EXPECT_EQ(wire.nodes[0].ns, "/");
  EXPECT_EQ(wire.nodes[0].name, "graph_probe");
  EXPECT_EQ(std::set<GidBytes>(wire.nodes[0].writers.begin(), wire.nodes[0].writers.end()), writers);
  EXPECT_EQ(std::set<GidBytes>(wire.nodes[0].readers.begin(), wire.nodes[0].readers.end()), readers);
  EXPECT_EQ(node.graph().current().node_entities_info_seq()[0].writer_gid_seq().size(), 2u);

  // Deleting an endpoint republishes the sample without it.
  const GidBytes odom_gid = gidOf(odom->raw()->guid());
  odom.reset();
  cmd.reset();
  got = observer.waitFor(
      [&](const auto& s) {
        return s.gid().data() == participant_gid &&
               gidSet(s.node_entities_info_seq()[0].writer_gid_seq()) == std::set<GidBytes>{gidOf(scan->raw()->guid())} &&
               s.node_entities_info_seq()[0].reader_gid_seq().empty();
      },
      10s);
  ASSERT_TRUE(got.has_value()) << "sample not republished after deleting /odom and /cmd_thrust endpoints";
  EXPECT_FALSE(gidSet(got->node_entities_info_seq()[0].writer_gid_seq()).count(odom_gid));
}

TEST(Ros2Graph, NodeNamesSplitIntoNamespace) {
  EXPECT_EQ(bd::splitNodeName("berth_sim"), std::make_pair(std::string("/"), std::string("berth_sim")));
  EXPECT_EQ(bd::splitNodeName("/berth_mppi"), std::make_pair(std::string("/"), std::string("berth_mppi")));
  EXPECT_EQ(bd::splitNodeName("/ns/sub/node"), std::make_pair(std::string("/ns/sub"), std::string("node")));
}

// berth_sim as a separate process: its graph sample lists exactly the endpoints a remote
// participant discovers from it (minus ros_discovery_info itself), on the expected topics.
TEST(Ros2Graph, SimProcessAnnouncesItsEndpoints) {
  DomainLease domain;
  GraphObserver observer(domain.id());
  ProcessGroup procs(testOutputDir("ros2_graph_sim"));
  const int sim = procs.start(
      "sim", {"berth_sim", "--domain", std::to_string(domain.id()), "--out", procs.logDir() + "/run", "--param",
              "lockstep.startup_timeout_s=30", "--param", "linger_s=0"});
  // The sim announces its endpoints as it creates them, its writers first; its readers are
  // /cmd_thrust, /dock/detection and the two of /estop (EstopSubscription: latched and volatile),
  // the volatile one last (SimTopics), so a sample with four readers lists them all. (Waiting for
  // two, then three, let fresh-clone CI runs compare a sample taken just before the last /estop
  // reader existed.)
  auto got = observer.waitFor(
      [](const auto& s) {
        return s.node_entities_info_seq().size() == 1 && s.node_entities_info_seq()[0].node_name() == "berth_sim" &&
               s.node_entities_info_seq()[0].writer_gid_seq().size() >= 6 &&
               s.node_entities_info_seq()[0].reader_gid_seq().size() >= 4;
      },
      20s);
  ASSERT_TRUE(got.has_value()) << procs.log(sim);
  const auto& n = got->node_entities_info_seq()[0];
  EXPECT_EQ(n.node_namespace(), "/");
  // Wait for discovery of all its endpoints, then compare.
  std::map<GidBytes, DiscoveredEndpoint> eps;
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < end) {
    eps = observer.endpointsOf(got->gid().data());
    if (eps.size() >= n.writer_gid_seq().size() + n.reader_gid_seq().size() + 1) break;
    std::this_thread::sleep_for(50ms);
  }
  std::set<std::string> writer_topics, reader_topics;
  for (const auto& g : n.writer_gid_seq()) {
    auto it = eps.find(g.data());
    ASSERT_NE(it, eps.end()) << "announced writer GID not among the sim's discovered endpoints";
    EXPECT_TRUE(it->second.writer);
    writer_topics.insert(it->second.topic);
  }
  for (const auto& g : n.reader_gid_seq()) {
    auto it = eps.find(g.data());
    ASSERT_NE(it, eps.end()) << "announced reader GID not among the sim's discovered endpoints";
    EXPECT_FALSE(it->second.writer);
    reader_topics.insert(it->second.topic);
  }
  for (const auto& [gid, ep] : eps) {
    if (ep.topic == bd::kDiscoveryInfoTopic) continue;
    const auto& seq = ep.writer ? n.writer_gid_seq() : n.reader_gid_seq();
    EXPECT_TRUE(gidSet(seq).count(gid)) << "endpoint on " << ep.topic << " missing from the graph sample";
  }
  for (const char* t : {"rt/clock", "rt/scan", "rt/odom", "rt/tf", "rt/tf_static", "rt/episode"}) {
    EXPECT_TRUE(writer_topics.count(t)) << t;
  }
  for (const char* t : {"rt/cmd_thrust", "rt/dock/detection", "rt/estop"}) EXPECT_TRUE(reader_topics.count(t)) << t;
  procs.stopAll();
}

// /tf and /tf_static from berth_sim: map -> base_link per step, base_link -> lidar latched.
TEST(Ros2Tf, SimPublishesMapBaseLinkAndStaticLidar) {
  DomainLease domain;
  ProcessGroup procs(testOutputDir("ros2_tf_sim"));
  const int ctl = procs.start("controller", {"berth_test_controller", "--domain", std::to_string(domain.id()),
                                             "--thrust", "4,4,0,0"});
  ASSERT_TRUE(procs.waitForLog(ctl, "ready", 10s)) << procs.log(ctl);
  const int sim = procs.start("sim", {"berth_sim", "--domain", std::to_string(domain.id()), "--out",
                                      procs.logDir() + "/run", "--param", "lockstep.require_perception=false",
                                      "--param", "episode.max_time=3", "--param", "linger_s=2"});
  std::mutex m;
  std::vector<tf2_msgs::msg::TFMessage> tf, tf_static;
  bd::Participant part(domain.id(), "tf_probe");
  auto s1 = part.subscribe<tf2_msgs::msg::TFMessage>("/tf", bd::QosProfile::kDefault, [&](const auto& t, const auto&) {
    std::lock_guard<std::mutex> l(m);
    tf.push_back(t);
  });
  auto s2 = part.subscribe<tf2_msgs::msg::TFMessage>("/tf_static", bd::QosProfile::kLatched,
                                                     [&](const auto& t, const auto&) {
                                                       std::lock_guard<std::mutex> l(m);
                                                       tf_static.push_back(t);
                                                     });
  ASSERT_TRUE(procs.waitExit(sim, 60s).has_value()) << procs.log(sim);
  std::lock_guard<std::mutex> l(m);
  ASSERT_FALSE(tf_static.empty()) << "no latched /tf_static";
  ASSERT_EQ(tf_static[0].transforms().size(), 1u);
  const auto& st = tf_static[0].transforms()[0];
  EXPECT_EQ(st.header().frame_id(), "base_link");
  EXPECT_EQ(st.child_frame_id(), "lidar");
  ASSERT_GT(tf.size(), 5u);
  double prev_x = -1e9;
  for (const auto& msg : tf) {
    ASSERT_EQ(msg.transforms().size(), 1u);
    const auto& t = msg.transforms()[0];
    EXPECT_EQ(t.header().frame_id(), "map");
    EXPECT_EQ(t.child_frame_id(), "base_link");
    const auto& q = t.transform().rotation();
    EXPECT_NEAR(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w(), 1.0, 1e-9);
    EXPECT_NEAR(q.x(), 0.0, 1e-12);  // planar: rotation about z only
    EXPECT_NEAR(q.y(), 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(t.transform().translation().z(), 0.0);
    prev_x = t.transform().translation().x();
  }
  EXPECT_GT(prev_x, -1e9);
}
