# Field definitions as in ROS 2 Jazzy (comments shortened); checked against the .idl beside it.
std_msgs/Header header
string child_frame_id
Transform transform
