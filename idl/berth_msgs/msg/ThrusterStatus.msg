# What each thruster's drive reports, as a motor controller reports faults: the command it
# received, the thrust it delivers, and a fault code. Same type as ThrusterStatus.idl.

uint8 FAULT_NONE=0         # the drive follows its command
uint8 FAULT_STUCK_ZERO=1   # drive off or propeller fouled: no thrust whatever the command
uint8 FAULT_STUCK_VALUE=2  # jammed: delivers a fixed thrust whatever the command

std_msgs/Header header     # stamp: sim time of the report; frame base_link
float64[4] commanded       # N, the (saturated) command each drive is executing, config order as ThrustCommand
float64[4] actual          # N, the thrust each drive delivers
uint8[4] fault             # FAULT_* above, per thruster
float64[4] fault_time      # s, sim time the fault began; -1 while FAULT_NONE
