// The wire format is ROS 2's: registered type names `pkg::msg::dds_::Name_` and XCDR1 (PLAIN_CDR,
// little endian) bytes. Each standard type's serialisation is compared with an encoding written
// by hand here from the rosidl field order — a swapped or missing field changes the bytes.
#include "berth/common/dds.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

using namespace berth::dds;

namespace {

// Minimal hand-written XCDR1 little-endian encoder: 4-byte encapsulation header {0, 1, 0, 0},
// then each primitive aligned to its size relative to the start of the body.
class Cdr {
 public:
  Cdr() : buf_{0x00, 0x01, 0x00, 0x00} {}
  template <class T>
  Cdr& put(T v) {
    align(sizeof(T));
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    buf_.insert(buf_.end(), p, p + sizeof(T));
    return *this;
  }
  Cdr& str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    buf_.insert(buf_.end(), s.begin(), s.end());
    buf_.push_back(0);
    return *this;
  }
  Cdr& time(std::int32_t sec, std::uint32_t ns) { return put(sec).put(ns); }
  Cdr& header(std::int32_t sec, std::uint32_t ns, const std::string& frame) { return time(sec, ns).str(frame); }
  Cdr& xyz(double x, double y, double z) { return put(x).put(y).put(z); }
  Cdr& quat(double x, double y, double z, double w) { return put(x).put(y).put(z).put(w); }
  const std::vector<std::uint8_t>& bytes() const { return buf_; }

 private:
  void align(std::size_t n) {
    while ((buf_.size() - 4) % n) buf_.push_back(0);
  }
  std::vector<std::uint8_t> buf_;
};

template <class Msg>
std::vector<std::uint8_t> serialize(Msg& m) {
  typename TypeSupportFor<Msg>::type ts;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(ts.getSerializedSizeProvider(&m)() + 16);
  EXPECT_TRUE(ts.serialize(&m, &payload));
  return {payload.data, payload.data + payload.length};
}

template <class Msg>
std::string typeName() {
  typename TypeSupportFor<Msg>::type ts;
  return ts.getName();
}

template <class Msg>
void expectBytes(Msg& m, const Cdr& expected) {
  const auto got = serialize(m);
  // fastcdr may pad the end to a multiple of 4; the body itself must match exactly.
  ASSERT_GE(got.size(), expected.bytes().size());
  ASSERT_LE(got.size(), expected.bytes().size() + 7);
  EXPECT_EQ(std::vector<std::uint8_t>(got.begin(), got.begin() + expected.bytes().size()), expected.bytes());
  // And it round-trips.
  typename TypeSupportFor<Msg>::type ts;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(got.size()));
  std::memcpy(payload.data, got.data(), got.size());
  payload.length = static_cast<std::uint32_t>(got.size());
  Msg back;
  ASSERT_TRUE(ts.deserialize(&payload, &back));
  EXPECT_TRUE(back == m);
}

std_msgs::msg::Header makeHeader(std::int32_t sec, std::uint32_t ns, const std::string& frame) {
  std_msgs::msg::Header h;
  h.stamp().sec(sec);
  h.stamp().nanosec(ns);
  h.frame_id(frame);
  return h;
}

}  // namespace

TEST(WireFormat, RegisteredTypeNamesAreRos2) {
  EXPECT_EQ(typeName<builtin_interfaces::msg::Time>(), "builtin_interfaces::msg::dds_::Time_");
  EXPECT_EQ(typeName<builtin_interfaces::msg::Duration>(), "builtin_interfaces::msg::dds_::Duration_");
  EXPECT_EQ(typeName<std_msgs::msg::Header>(), "std_msgs::msg::dds_::Header_");
  EXPECT_EQ(typeName<std_msgs::msg::ColorRGBA>(), "std_msgs::msg::dds_::ColorRGBA_");
  EXPECT_EQ(typeName<std_msgs::msg::Bool>(), "std_msgs::msg::dds_::Bool_");
  EXPECT_EQ(typeName<geometry_msgs::msg::Point>(), "geometry_msgs::msg::dds_::Point_");
  EXPECT_EQ(typeName<geometry_msgs::msg::Quaternion>(), "geometry_msgs::msg::dds_::Quaternion_");
  EXPECT_EQ(typeName<geometry_msgs::msg::Pose>(), "geometry_msgs::msg::dds_::Pose_");
  EXPECT_EQ(typeName<geometry_msgs::msg::PoseStamped>(), "geometry_msgs::msg::dds_::PoseStamped_");
  EXPECT_EQ(typeName<geometry_msgs::msg::Vector3>(), "geometry_msgs::msg::dds_::Vector3_");
  EXPECT_EQ(typeName<geometry_msgs::msg::Twist>(), "geometry_msgs::msg::dds_::Twist_");
  EXPECT_EQ(typeName<geometry_msgs::msg::PoseWithCovariance>(), "geometry_msgs::msg::dds_::PoseWithCovariance_");
  EXPECT_EQ(typeName<geometry_msgs::msg::TwistWithCovariance>(), "geometry_msgs::msg::dds_::TwistWithCovariance_");
  EXPECT_EQ(typeName<geometry_msgs::msg::Transform>(), "geometry_msgs::msg::dds_::Transform_");
  EXPECT_EQ(typeName<geometry_msgs::msg::TransformStamped>(), "geometry_msgs::msg::dds_::TransformStamped_");
  EXPECT_EQ(typeName<sensor_msgs::msg::LaserScan>(), "sensor_msgs::msg::dds_::LaserScan_");
  EXPECT_EQ(typeName<sensor_msgs::msg::CompressedImage>(), "sensor_msgs::msg::dds_::CompressedImage_");
  EXPECT_EQ(typeName<nav_msgs::msg::Odometry>(), "nav_msgs::msg::dds_::Odometry_");
  EXPECT_EQ(typeName<nav_msgs::msg::Path>(), "nav_msgs::msg::dds_::Path_");
  EXPECT_EQ(typeName<visualization_msgs::msg::Marker>(), "visualization_msgs::msg::dds_::Marker_");
  EXPECT_EQ(typeName<visualization_msgs::msg::MarkerArray>(), "visualization_msgs::msg::dds_::MarkerArray_");
  EXPECT_EQ(typeName<visualization_msgs::msg::UVCoordinate>(), "visualization_msgs::msg::dds_::UVCoordinate_");
  EXPECT_EQ(typeName<visualization_msgs::msg::MeshFile>(), "visualization_msgs::msg::dds_::MeshFile_");
  EXPECT_EQ(typeName<rosgraph_msgs::msg::Clock>(), "rosgraph_msgs::msg::dds_::Clock_");
  EXPECT_EQ(typeName<tf2_msgs::msg::TFMessage>(), "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_EQ(typeName<berth_msgs::msg::ThrustCommand>(), "berth_msgs::msg::dds_::ThrustCommand_");
  EXPECT_EQ(typeName<berth_msgs::msg::DockDetection>(), "berth_msgs::msg::dds_::DockDetection_");
  EXPECT_EQ(typeName<berth_msgs::msg::EpisodeStatus>(), "berth_msgs::msg::dds_::EpisodeStatus_");
  EXPECT_EQ(typeName<berth_msgs::msg::WallSegment>(), "berth_msgs::msg::dds_::WallSegment_");
  EXPECT_EQ(typeName<berth_msgs::msg::ThrusterStatus>(), "berth_msgs::msg::dds_::ThrusterStatus_");
}

TEST(WireFormat, TimeDurationClock) {
  builtin_interfaces::msg::Time t;
  t.sec(-3);
  t.nanosec(123456789);
  expectBytes(t, Cdr().time(-3, 123456789));
  builtin_interfaces::msg::Duration d;
  d.sec(7);
  d.nanosec(5);
  expectBytes(d, Cdr().time(7, 5));
  rosgraph_msgs::msg::Clock c;
  c.clock(t);
  expectBytes(c, Cdr().time(-3, 123456789));
}

TEST(WireFormat, HeaderAndColor) {
  auto h = makeHeader(12, 34, "map");
  expectBytes(h, Cdr().header(12, 34, "map"));
  std_msgs::msg::ColorRGBA c;
  c.r(0.1f);
  c.g(0.2f);
  c.b(0.3f);
  c.a(1.0f);
  expectBytes(c, Cdr().put(0.1f).put(0.2f).put(0.3f).put(1.0f));
  std_msgs::msg::Bool b;  // /estop
  b.data(true);
  expectBytes(b, Cdr().put<std::uint8_t>(1));
}

TEST(WireFormat, GeometryTypes) {
  geometry_msgs::msg::Point p;
  p.x(1.5);
  p.y(-2.5);
  p.z(3.0);
  expectBytes(p, Cdr().xyz(1.5, -2.5, 3.0));
  geometry_msgs::msg::Vector3 v;
  v.x(4);
  v.y(5);
  v.z(6);
  expectBytes(v, Cdr().xyz(4, 5, 6));
  geometry_msgs::msg::Quaternion q;
  q.x(0.1);
  q.y(0.2);
  q.z(0.3);
  q.w(0.9);
  expectBytes(q, Cdr().quat(0.1, 0.2, 0.3, 0.9));
  geometry_msgs::msg::Pose pose;
  pose.position(p);
  pose.orientation(q);
  expectBytes(pose, Cdr().xyz(1.5, -2.5, 3.0).quat(0.1, 0.2, 0.3, 0.9));
  geometry_msgs::msg::PoseStamped ps;
  ps.header(makeHeader(1, 2, "map"));  // 4+4+4+4 = 16 bytes: the doubles need no padding
  ps.pose(pose);
  expectBytes(ps, Cdr().header(1, 2, "map").xyz(1.5, -2.5, 3.0).quat(0.1, 0.2, 0.3, 0.9));
  geometry_msgs::msg::PoseStamped ps2;
  ps2.header(makeHeader(1, 2, "odom"));  // 17 bytes: 7 bytes padding before the first double
  ps2.pose(pose);
  expectBytes(ps2, Cdr().header(1, 2, "odom").xyz(1.5, -2.5, 3.0).quat(0.1, 0.2, 0.3, 0.9));
  geometry_msgs::msg::Twist tw;
  tw.linear(v);
  geometry_msgs::msg::Vector3 ang;
  ang.x(-1);
  ang.y(-2);
  ang.z(-3);
  tw.angular(ang);
  expectBytes(tw, Cdr().xyz(4, 5, 6).xyz(-1, -2, -3));
  geometry_msgs::msg::Transform tf;
  tf.translation(v);
  tf.rotation(q);
  expectBytes(tf, Cdr().xyz(4, 5, 6).quat(0.1, 0.2, 0.3, 0.9));
  geometry_msgs::msg::TransformStamped tfs;
  tfs.header(makeHeader(3, 4, "map"));
  tfs.child_frame_id("base_link");
  tfs.transform(tf);
  expectBytes(tfs, Cdr().header(3, 4, "map").str("base_link").xyz(4, 5, 6).quat(0.1, 0.2, 0.3, 0.9));
  tf2_msgs::msg::TFMessage tfm;
  tfm.transforms().push_back(tfs);
  tfm.transforms().push_back(tfs);
  Cdr e;
  e.put<std::uint32_t>(2);
  for (int i = 0; i < 2; ++i) e.header(3, 4, "map").str("base_link").xyz(4, 5, 6).quat(0.1, 0.2, 0.3, 0.9);
  expectBytes(tfm, e);
}

TEST(WireFormat, CovariancesAndOdometry) {
  geometry_msgs::msg::PoseWithCovariance pc;
  pc.pose().position().x(1);
  pc.pose().orientation().w(1);
  for (int i = 0; i < 36; ++i) pc.covariance()[i] = i * 0.5;
  Cdr e1;
  e1.xyz(1, 0, 0).quat(0, 0, 0, 1);
  for (int i = 0; i < 36; ++i) e1.put(i * 0.5);
  expectBytes(pc, e1);
  geometry_msgs::msg::TwistWithCovariance tc;
  tc.twist().linear().x(0.25);
  tc.twist().angular().z(-0.5);
  for (int i = 0; i < 36; ++i) tc.covariance()[i] = -i;
  Cdr e2;
  e2.xyz(0.25, 0, 0).xyz(0, 0, -0.5);
  for (int i = 0; i < 36; ++i) e2.put(static_cast<double>(-i));
  expectBytes(tc, e2);
  nav_msgs::msg::Odometry o;
  o.header(makeHeader(5, 6, "map"));
  o.child_frame_id("base_link");
  o.pose(pc);
  o.twist(tc);
  Cdr e3;
  e3.header(5, 6, "map").str("base_link").xyz(1, 0, 0).quat(0, 0, 0, 1);
  for (int i = 0; i < 36; ++i) e3.put(i * 0.5);
  e3.xyz(0.25, 0, 0).xyz(0, 0, -0.5);
  for (int i = 0; i < 36; ++i) e3.put(static_cast<double>(-i));
  expectBytes(o, e3);
}

TEST(WireFormat, LaserScanAndCompressedImage) {
  sensor_msgs::msg::LaserScan s;
  s.header(makeHeader(9, 10, "lidar"));
  s.angle_min(-3.0f);
  s.angle_max(3.0f);
  s.angle_increment(0.5f);
  s.time_increment(0.0f);
  s.scan_time(0.2f);
  s.range_min(0.1f);
  s.range_max(50.0f);
  s.ranges({1.0f, std::numeric_limits<float>::infinity(), 2.5f});
  s.intensities({});
  Cdr e;
  e.header(9, 10, "lidar").put(-3.0f).put(3.0f).put(0.5f).put(0.0f).put(0.2f).put(0.1f).put(50.0f);
  e.put<std::uint32_t>(3).put(1.0f).put(std::numeric_limits<float>::infinity()).put(2.5f);
  e.put<std::uint32_t>(0);
  expectBytes(s, e);
  sensor_msgs::msg::CompressedImage img;
  img.header(makeHeader(1, 1, "cam"));
  img.format("png");
  img.data({1, 2, 3});
  expectBytes(img, Cdr().header(1, 1, "cam").str("png").put<std::uint32_t>(3).put<std::uint8_t>(1).put<std::uint8_t>(2).put<std::uint8_t>(3));
}

TEST(WireFormat, PathMarkerAndFriends) {
  geometry_msgs::msg::PoseStamped ps;
  ps.header(makeHeader(1, 2, "map"));
  ps.pose().position().x(2);
  ps.pose().orientation().w(1);
  nav_msgs::msg::Path path;
  path.header(makeHeader(1, 2, "map"));
  path.poses({ps, ps});
  Cdr ep;
  ep.header(1, 2, "map").put<std::uint32_t>(2);
  for (int i = 0; i < 2; ++i) ep.header(1, 2, "map").xyz(2, 0, 0).quat(0, 0, 0, 1);
  expectBytes(path, ep);

  visualization_msgs::msg::UVCoordinate uv;
  uv.u(0.25f);
  uv.v(0.75f);
  expectBytes(uv, Cdr().put(0.25f).put(0.75f));
  visualization_msgs::msg::MeshFile mf;
  mf.filename("a.stl");
  mf.data({9});
  expectBytes(mf, Cdr().str("a.stl").put<std::uint32_t>(1).put<std::uint8_t>(9));

  visualization_msgs::msg::Marker m;
  m.header(makeHeader(4, 5, "map"));
  m.ns("walls");
  m.id(3);
  m.type(visualization_msgs::msg::Marker_Constants::LINE_LIST);
  m.action(visualization_msgs::msg::Marker_Constants::ADD);
  m.pose().orientation().w(1);
  m.scale().x(0.1);
  m.color().r(1.0f);
  m.color().a(1.0f);
  m.lifetime().sec(1);
  m.frame_locked(true);
  geometry_msgs::msg::Point p;
  p.x(8);
  p.y(-5);
  m.points({p});
  std_msgs::msg::ColorRGBA c;
  c.g(1.0f);
  m.colors({c});
  m.texture_resource("");
  m.text("dock");
  m.mesh_resource("");
  m.mesh_use_embedded_materials(false);
  Cdr em;
  em.header(4, 5, "map").str("walls").put<std::int32_t>(3).put<std::int32_t>(5).put<std::int32_t>(0);
  em.xyz(0, 0, 0).quat(0, 0, 0, 1).xyz(0.1, 0, 0).put(1.0f).put(0.0f).put(0.0f).put(1.0f);
  em.time(1, 0).put<std::uint8_t>(1);
  em.put<std::uint32_t>(1).xyz(8, -5, 0);
  em.put<std::uint32_t>(1).put(0.0f).put(1.0f).put(0.0f).put(0.0f);
  em.str("");                                              // texture_resource
  em.header(0, 0, "").str("").put<std::uint32_t>(0);       // texture (CompressedImage)
  em.put<std::uint32_t>(0);                                // uv_coordinates
  em.str("dock").str("");                                  // text, mesh_resource
  em.str("").put<std::uint32_t>(0);                        // mesh_file
  em.put<std::uint8_t>(0);                                 // mesh_use_embedded_materials
  expectBytes(m, em);

  visualization_msgs::msg::MarkerArray ma;
  ma.markers({m});
  Cdr ea;
  ea.put<std::uint32_t>(1);
  // The element re-aligns from the array's own offset: re-encode the marker after the count.
  ea.header(4, 5, "map").str("walls").put<std::int32_t>(3).put<std::int32_t>(5).put<std::int32_t>(0);
  ea.xyz(0, 0, 0).quat(0, 0, 0, 1).xyz(0.1, 0, 0).put(1.0f).put(0.0f).put(0.0f).put(1.0f);
  ea.time(1, 0).put<std::uint8_t>(1);
  ea.put<std::uint32_t>(1).xyz(8, -5, 0);
  ea.put<std::uint32_t>(1).put(0.0f).put(1.0f).put(0.0f).put(0.0f);
  ea.str("").header(0, 0, "").str("").put<std::uint32_t>(0).put<std::uint32_t>(0).str("dock").str("");
  ea.str("").put<std::uint32_t>(0).put<std::uint8_t>(0);
  expectBytes(ma, ea);
}

TEST(WireFormat, TopicNameMangling) {
  EXPECT_EQ(rosTopicName("/scan"), "rt/scan");
  EXPECT_EQ(rosTopicName("scan"), "rt/scan");
  EXPECT_EQ(rosTopicName("/dock/detection"), "rt/dock/detection");
  EXPECT_EQ(rosTopicName("/boat1/mppi/path"), "rt/boat1/mppi/path");
  EXPECT_THROW(rosTopicName(""), DdsError);
  EXPECT_THROW(rosTopicName("/"), DdsError);
  EXPECT_THROW(rosTopicName("/a//b"), DdsError);
  EXPECT_THROW(rosTopicName("/scan/"), DdsError);
  EXPECT_THROW(rosTopicName("/sc an"), DdsError);
  EXPECT_THROW(rosTopicName("/9lives"), DdsError);
}

TEST(WireFormat, QosProfilesSetEveryPolicy) {
  const auto sensor = writerQos(QosProfile::kSensorData);
  EXPECT_EQ(sensor.reliability().kind, eprosima::fastdds::dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(sensor.history().depth, 5);
  const auto def = readerQos(QosProfile::kDefault);
  EXPECT_EQ(def.reliability().kind, eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(def.durability().kind, eprosima::fastdds::dds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(def.history().kind, eprosima::fastdds::dds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(def.history().depth, 10);
  const auto latched = writerQos(QosProfile::kLatched);
  EXPECT_EQ(latched.durability().kind, eprosima::fastdds::dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(latched.history().depth, 1);
  const auto clock = readerQos(QosProfile::kClock);
  EXPECT_EQ(clock.reliability().kind, eprosima::fastdds::dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(clock.history().depth, 1);
  const auto dl = readerQos(QosProfile::kDefault, EndpointOptions{std::chrono::milliseconds(500), {}});
  EXPECT_EQ(dl.deadline().period.seconds, 0);
  EXPECT_EQ(dl.deadline().period.nanosec, 500000000u);
}

TEST(WireFormat, SimTimeConversion) {
  const auto t = toTimeMsg(12.3);
  EXPECT_EQ(t.sec(), 12);
  EXPECT_EQ(t.nanosec(), 300000000u);
  EXPECT_NEAR(fromTimeMsg(t), 12.3, 1e-9);
  const auto t2 = toTimeMsg(0.9999999999);
  EXPECT_EQ(t2.sec(), 1);
  EXPECT_EQ(t2.nanosec(), 0u);
}
