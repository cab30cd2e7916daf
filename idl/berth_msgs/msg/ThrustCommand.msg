# The controller's thrust allocation for one control step. Same type as ThrustCommand.idl.

uint8 MODE_DOCKING=0  # optimising towards the tracked dock
uint8 MODE_SEARCH=1   # no fresh dock estimate: explore around seen walls, or hold and turn
uint8 MODE_HOLD=2     # commanded to hold (e.g. estimate stale)
uint8 MODE_IDLE=3     # episode over or not started: zero thrust

std_msgs/Header header     # stamp: sim time of the odometry this answers; frame base_link
uint64 step                # control step answered (sim time / control period), for lockstep
float64[4] thrust          # N, per thruster in config order (default: surge stbd, surge port, sway bow, sway stern)
uint8 mode                 # MODE_* above
float64 cost               # cost of the optimal rollout (dimensionless)
float32 compute_time_ms    # wall time of this controller cycle, ms
