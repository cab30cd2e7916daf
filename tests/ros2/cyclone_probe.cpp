#include "cyclone_probe.hpp"

#include <dds/dds.h>

#include "berth_msgs/msg/DockDetection.h"
#include "berth_msgs/msg/ThrustCommand.h"
#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/LaserScan.h"

#include <stdexcept>

namespace berth::cyclone {

namespace {
void check(dds_entity_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error(what + ": " + dds_strretcode(e));
}
dds_qos_t* qos(bool reliable) {
  dds_qos_t* q = dds_create_qos();
  if (reliable) {
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  } else {
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, xcdr1);
  return q;
}
template <class T, class Fn>
void takeAll(dds_entity_t reader, Fn fn) {
  if (reader <= 0) throw std::runtime_error("take on a topic not subscribed");
  void* samples[32] = {nullptr};
  dds_sample_info_t infos[32];
  for (;;) {
    const dds_return_t n = dds_take(reader, samples, infos, 32, 32);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      if (infos[i].valid_data) fn(*static_cast<const T*>(samples[i]));
    }
    dds_return_loan(reader, samples, n);
  }
}
double stampOf(const builtin_interfaces_msg_Time& t) { return t.sec + 1e-9 * t.nanosec; }
}  // namespace

struct Probe::Impl {
  dds_entity_t pp = 0;
  std::vector<std::unique_ptr<std::string>> names;
  std::vector<std::unique_ptr<dds_topic_descriptor_t>> descs;
  dds_entity_t odom_r = 0, scan_r = 0, cmd_r = 0, det_r = 0, cmd_w = 0;

  dds_entity_t topic(const dds_topic_descriptor_t& src, const std::string& ros_dds_type, const std::string& name) {
    names.push_back(std::make_unique<std::string>(ros_dds_type));
    descs.push_back(std::make_unique<dds_topic_descriptor_t>(dds_topic_descriptor_t{
        src.m_size, src.m_align, src.m_flagset, src.m_nkeys, names.back()->c_str(), src.m_keys, src.m_nops, src.m_ops,
        src.m_meta, {nullptr, 0}, {nullptr, 0}, src.restrict_data_representation}));
    const dds_entity_t t = dds_create_topic(pp, descs.back().get(), name.c_str(), nullptr, nullptr);
    check(t, "dds_create_topic " + name);
    return t;
  }
  dds_entity_t reader(dds_entity_t t, bool reliable) {
    dds_qos_t* q = qos(reliable);
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    const dds_entity_t r = dds_create_reader(pp, t, q, nullptr);
    dds_delete_qos(q);
    check(r, "dds_create_reader");
    return r;
  }
};

Probe::Probe(int domain) : impl_(std::make_unique<Impl>()) {
  impl_->pp = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  check(impl_->pp, "dds_create_participant");
}
Probe::~Probe() { dds_delete(impl_->pp); }

void Probe::subscribeOdom() {
  impl_->odom_r = impl_->reader(impl_->topic(nav_msgs_msg_Odometry_desc, "nav_msgs::msg::dds_::Odometry_", "rt/odom"), true);
}
void Probe::subscribeScan() {
  impl_->scan_r =
      impl_->reader(impl_->topic(sensor_msgs_msg_LaserScan_desc, "sensor_msgs::msg::dds_::LaserScan_", "rt/scan"), false);
}
void Probe::subscribeCmd() {
  impl_->cmd_r = impl_->reader(
      impl_->topic(berth_msgs_msg_ThrustCommand_desc, "berth_msgs::msg::dds_::ThrustCommand_", "rt/cmd_thrust"), true);
}
void Probe::subscribeDetection() {
  impl_->det_r = impl_->reader(
      impl_->topic(berth_msgs_msg_DockDetection_desc, "berth_msgs::msg::dds_::DockDetection_", "rt/dock/detection"),
      true);
}
void Probe::advertiseCmd() {
  const auto t =
      impl_->topic(berth_msgs_msg_ThrustCommand_desc, "berth_msgs::msg::dds_::ThrustCommand_", "rt/cmd_thrust");
  dds_qos_t* q = qos(true);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  impl_->cmd_w = dds_create_writer(impl_->pp, t, q, nullptr);
  dds_delete_qos(q);
  check(impl_->cmd_w, "dds_create_writer rt/cmd_thrust");
}

std::vector<Odom> Probe::takeOdom() {
  std::vector<Odom> out;
  takeAll<nav_msgs_msg_Odometry>(impl_->odom_r, [&](const nav_msgs_msg_Odometry& o) {
    const auto& p = o.pose.pose;
    out.push_back({stampOf(o.header.stamp), o.header.frame_id, o.child_frame_id, p.position.x, p.position.y,
                   p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w, o.twist.twist.linear.x});
  });
  return out;
}
std::vector<Scan> Probe::takeScan() {
  std::vector<Scan> out;
  takeAll<sensor_msgs_msg_LaserScan>(impl_->scan_r, [&](const sensor_msgs_msg_LaserScan& s) {
    out.push_back({s.header.frame_id, s.angle_min, s.angle_max, s.angle_increment, s.range_min, s.range_max,
                   std::vector<float>(s.ranges._buffer, s.ranges._buffer + s.ranges._length)});
  });
  return out;
}
std::vector<Cmd> Probe::takeCmd() {
  std::vector<Cmd> out;
  takeAll<berth_msgs_msg_ThrustCommand>(impl_->cmd_r, [&](const berth_msgs_msg_ThrustCommand& c) {
    out.push_back({c.header.stamp.sec, c.header.stamp.nanosec, c.header.frame_id, c.step,
                   {c.thrust[0], c.thrust[1], c.thrust[2], c.thrust[3]}});
  });
  return out;
}
std::vector<Detection> Probe::takeDetection() {
  std::vector<Detection> out;
  takeAll<berth_msgs_msg_DockDetection>(impl_->det_r, [&](const berth_msgs_msg_DockDetection& c) {
    Detection d;
    d.sec = c.header.stamp.sec;
    d.frame_id = c.header.frame_id;
    d.detected = c.detected;
    d.measured = c.measured;
    d.center_x = c.center.x;
    d.center_y = c.center.y;
    d.orientation = c.orientation;
    d.entry_x = c.entry.x;
    for (std::uint32_t i = 0; i < c.walls._length; ++i) {
      const auto& w = c.walls._buffer[i];
      d.walls.push_back({w.start.x, w.end.y, w.clearance, w.role, w.num_points});
    }
    d.min_clearance = c.min_clearance;
    d.quality = c.quality;
    for (int i = 0; i < 9; ++i) d.pose_covariance[static_cast<std::size_t>(i)] = c.pose_covariance[i];
    d.num_points = c.num_points;
    d.visible_walls = c.visible_walls;
    d.age = c.age;
    d.processing_time_ms = c.processing_time_ms;
    out.push_back(std::move(d));
  });
  return out;
}

bool Probe::publishCmd(const Cmd& c) {
  berth_msgs_msg_ThrustCommand m{};
  m.header.stamp.sec = c.sec;
  m.header.stamp.nanosec = c.nanosec;
  std::string frame = c.frame_id;
  m.header.frame_id = frame.data();
  m.step = c.step;
  for (int i = 0; i < 4; ++i) m.thrust[i] = c.thrust[static_cast<std::size_t>(i)];
  return dds_write(impl_->cmd_w, &m) == DDS_RETCODE_OK;
}

}  // namespace berth::cyclone
