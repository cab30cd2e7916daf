# Field definitions as in ROS 2 Jazzy (comments shortened); checked against the .idl beside it.
Twist twist
float64[36] covariance
