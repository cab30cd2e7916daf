# Field definitions as in ROS 2 Jazzy (comments shortened); checked against the .idl beside it.
Pose pose
float64[36] covariance
