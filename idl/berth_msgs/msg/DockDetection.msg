# The perception's dock estimate for one scan, in the world frame. Published once per scan,
# also when nothing was detected (lockstep needs the answer). Same type as DockDetection.idl.

uint8 BERTH_SLIP=0
uint8 BERTH_ALONGSIDE=1

std_msgs/Header header       # stamp: the scan's stamp (lockstep key); frame_id: map
bool detected                # a dock estimate is available (fresh or tracked)
bool measured                # this scan itself produced a detection (false: tracked only)
geometry_msgs/Point center   # m, dock centre (between the side walls, mid-length), map
float64 orientation          # rad, heading of a vessel berthed in the dock, map
geometry_msgs/Point entry    # m, entry point d_entry in front of the open face (eq. 16), map
WallSegment[] walls          # detected walls (segments in map)
float64 min_clearance        # m, min over walls of the hull-corner clearance; +inf if no wall
float64 quality              # [0, 1], template fit quality (1: all walls, tight fit)
float64[9] pose_covariance   # row-major 3x3 over (x m, y m, theta rad) of the dock pose
uint32 num_points            # LiDAR points attributed to the dock in this scan
uint32 visible_walls         # walls seen in this scan (0..3)
float64 age                  # s, time since the last scan that measured the dock
float32 processing_time_ms   # wall time spent on this scan, ms
uint8 berth_type             # BERTH_SLIP, or BERTH_ALONGSIDE: a gap along a quay (orientation along it, the quay to starboard)
string berth_id              # berth survey mode (berths.survey): the chosen berth's id, B<n>; "" otherwise or none chosen
string target_reason         # berth survey mode: why this berth (and why the last one was left, if it was)
