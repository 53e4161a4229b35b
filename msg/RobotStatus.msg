uint8 ROLE_MASTER=0
uint8 ROLE_SLAVE=1

uint8 STATE_IDLE=0
uint8 STATE_SWEEPING=1
uint8 STATE_PLANNING=2
uint8 STATE_NAVIGATING=3
uint8 STATE_SCANNING=4
uint8 STATE_DONE=5
uint8 STATE_DOWN=6
uint8 STATE_ERROR=7

Header header
string robot
uint8 role
uint8 state
geometry_msgs/Pose2D pose
uint32 current_task
float32 explored_fraction
uint32 tasks_done
uint32 tasks_total
string detail
