# Field definitions as in ROS 2 Jazzy (comments shortened); checked against the .idl beside it.
float64 x
float64 y
float64 z
float64 w
