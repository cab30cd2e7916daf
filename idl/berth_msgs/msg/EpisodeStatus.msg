# The simulator's episode state and metrics so far (latched). Same type as EpisodeStatus.idl.

uint8 STATE_RUNNING=0
uint8 STATE_DOCKED=1     # held the docked tolerances for hold_time
uint8 STATE_COLLISION=2  # hull touched a wall
uint8 STATE_TIMEOUT=3    # max_time reached
uint8 STATE_ABORTED=4    # stopped by a signal or an error

std_msgs/Header header   # stamp: sim time; frame_id: map
uint8 state              # STATE_* above
uint64 step              # control steps completed
float64 sim_time         # s
float64 position_error   # m, vessel centre to dock centre
float64 angle_error_deg  # deg, heading error to the dock orientation
float64 speed            # m/s, |(u, v)|
float64 yaw_rate         # rad/s
float64 min_clearance    # m, smallest hull-to-wall distance so far
float64 time_in_warning  # s, time with clearance below the warning distance (0.5 m)
float64 path_length      # m
float64 hold_time        # s, time the docked tolerances have held continuously
uint32 missed_deadlines  # control or perception answers that did not arrive in time
string berth             # the berth judged (world berth id) when the world has several; "" otherwise
string target            # the perception's chosen berth (DockDetection.berth_id), "" when none
string target_reason     # the perception's reason for it (DockDetection.target_reason)
