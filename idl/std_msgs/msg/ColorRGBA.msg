# Field definitions as in ROS 2 Jazzy (comments shortened); checked against the .idl beside it.
float32 r
float32 g
float32 b
float32 a
