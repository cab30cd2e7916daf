// The generated ROS 2-compatible message types (fastddsgen -typeros2 from idl/) and the map
// from each message class to its Fast DDS type support. Adding a type: add its IDL under
// idl/<pkg>/msg/, include its PubSubTypes header here and add a BERTH_TYPE_SUPPORT line.
#pragma once

#include "berth_msgs/msg/BerthDetectionArrayPubSubTypes.h"
#include "berth_msgs/msg/BerthDetectionPubSubTypes.h"
#include "berth_msgs/msg/DockDetectionPubSubTypes.h"
#include "berth_msgs/msg/EpisodeStatusPubSubTypes.h"
#include "berth_msgs/msg/ThrustCommandPubSubTypes.h"
#include "berth_msgs/msg/ThrusterStatusPubSubTypes.h"
#include "berth_msgs/msg/WallSegmentPubSubTypes.h"
#include "builtin_interfaces/msg/DurationPubSubTypes.h"
#include "diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "diagnostic_msgs/msg/DiagnosticStatusPubSubTypes.h"
#include "diagnostic_msgs/msg/KeyValuePubSubTypes.h"
#include "builtin_interfaces/msg/TimePubSubTypes.h"
#include "geometry_msgs/msg/PointPubSubTypes.h"
#include "geometry_msgs/msg/PosePubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "geometry_msgs/msg/PoseWithCovariancePubSubTypes.h"
#include "geometry_msgs/msg/QuaternionPubSubTypes.h"
#include "geometry_msgs/msg/TransformPubSubTypes.h"
#include "geometry_msgs/msg/TransformStampedPubSubTypes.h"
#include "geometry_msgs/msg/TwistPubSubTypes.h"
#include "geometry_msgs/msg/TwistWithCovariancePubSubTypes.h"
#include "geometry_msgs/msg/Vector3PubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "nav_msgs/msg/PathPubSubTypes.h"
#include "rmw_dds_common/msg/GidPubSubTypes.h"
#include "rmw_dds_common/msg/NodeEntitiesInfoPubSubTypes.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"
#include "rosgraph_msgs/msg/ClockPubSubTypes.h"
#include "sensor_msgs/msg/CompressedImagePubSubTypes.h"
#include "sensor_msgs/msg/LaserScanPubSubTypes.h"
#include "std_msgs/msg/BoolPubSubTypes.h"
#include "std_msgs/msg/ColorRGBAPubSubTypes.h"
#include "std_msgs/msg/HeaderPubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "visualization_msgs/msg/MarkerPubSubTypes.h"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"
#include "visualization_msgs/msg/MeshFilePubSubTypes.h"
#include "visualization_msgs/msg/UVCoordinatePubSubTypes.h"

namespace berth::dds {

template <class Msg>
struct TypeSupportFor;  // specialised below for every generated message

#define BERTH_TYPE_SUPPORT(pkg, Name)                 \
  template <>                                         \
  struct TypeSupportFor<pkg::msg::Name> {             \
    using type = pkg::msg::Name##PubSubType;          \
  };
BERTH_TYPE_SUPPORT(berth_msgs, BerthDetection)
BERTH_TYPE_SUPPORT(berth_msgs, BerthDetectionArray)
BERTH_TYPE_SUPPORT(berth_msgs, DockDetection)
BERTH_TYPE_SUPPORT(berth_msgs, EpisodeStatus)
BERTH_TYPE_SUPPORT(berth_msgs, ThrustCommand)
BERTH_TYPE_SUPPORT(berth_msgs, ThrusterStatus)
BERTH_TYPE_SUPPORT(berth_msgs, WallSegment)
BERTH_TYPE_SUPPORT(builtin_interfaces, Duration)
BERTH_TYPE_SUPPORT(builtin_interfaces, Time)
BERTH_TYPE_SUPPORT(diagnostic_msgs, DiagnosticArray)
BERTH_TYPE_SUPPORT(diagnostic_msgs, DiagnosticStatus)
BERTH_TYPE_SUPPORT(diagnostic_msgs, KeyValue)
BERTH_TYPE_SUPPORT(geometry_msgs, Point)
BERTH_TYPE_SUPPORT(geometry_msgs, Pose)
BERTH_TYPE_SUPPORT(geometry_msgs, PoseStamped)
BERTH_TYPE_SUPPORT(geometry_msgs, PoseWithCovariance)
BERTH_TYPE_SUPPORT(geometry_msgs, Quaternion)
BERTH_TYPE_SUPPORT(geometry_msgs, Transform)
BERTH_TYPE_SUPPORT(geometry_msgs, TransformStamped)
BERTH_TYPE_SUPPORT(geometry_msgs, Twist)
BERTH_TYPE_SUPPORT(geometry_msgs, TwistWithCovariance)
BERTH_TYPE_SUPPORT(geometry_msgs, Vector3)
BERTH_TYPE_SUPPORT(nav_msgs, Odometry)
BERTH_TYPE_SUPPORT(nav_msgs, Path)
BERTH_TYPE_SUPPORT(rmw_dds_common, Gid)
BERTH_TYPE_SUPPORT(rmw_dds_common, NodeEntitiesInfo)
BERTH_TYPE_SUPPORT(rmw_dds_common, ParticipantEntitiesInfo)
BERTH_TYPE_SUPPORT(rosgraph_msgs, Clock)
BERTH_TYPE_SUPPORT(sensor_msgs, CompressedImage)
BERTH_TYPE_SUPPORT(sensor_msgs, LaserScan)
BERTH_TYPE_SUPPORT(std_msgs, Bool)
BERTH_TYPE_SUPPORT(std_msgs, ColorRGBA)
BERTH_TYPE_SUPPORT(std_msgs, Header)
BERTH_TYPE_SUPPORT(std_msgs, String)
BERTH_TYPE_SUPPORT(tf2_msgs, TFMessage)
BERTH_TYPE_SUPPORT(visualization_msgs, Marker)
BERTH_TYPE_SUPPORT(visualization_msgs, MarkerArray)
BERTH_TYPE_SUPPORT(visualization_msgs, MeshFile)
BERTH_TYPE_SUPPORT(visualization_msgs, UVCoordinate)
#undef BERTH_TYPE_SUPPORT

}  // namespace berth::dds
