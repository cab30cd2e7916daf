# One detected dock wall, as a segment in the frame of the enclosing message's header
# (DockDetection: map). Same type as WallSegment.idl (checked by tests/ros2/check_msg_idl.py).

uint8 ROLE_UNKNOWN=0
uint8 ROLE_LEFT=1   # side wall on the port side of a berthed vessel
uint8 ROLE_RIGHT=2  # side wall on the starboard side of a berthed vessel
uint8 ROLE_BACK=3   # the closed end of the U

geometry_msgs/Point start  # m, segment end point
geometry_msgs/Point end    # m, segment end point
uint8 role                 # ROLE_* above
float64 clearance          # m, min distance from the 4 hull corners to this segment (eq. 15)
uint32 num_points          # LiDAR points assigned to this wall in the last scan (0: from the template)
