# A place to be 3D-scanned by a slave (thesis 3.2, 5.5).
uint8 STATE_OPEN=0
uint8 STATE_ASSIGNED=1
uint8 STATE_RESERVED=2
uint8 STATE_IN_PROGRESS=3
uint8 STATE_DONE=4
uint8 STATE_FAILED=5

uint32 id
geometry_msgs/Pose2D place
# exploration step in which the place was found (the "group" of Alg. 5.3)
uint32 group
time detection_time
string master
string assigned_slave
uint8 state
# claim epoch of a slave-to-slave reservation (distributed strategy, see
# include/coop_mapping/allocation/negotiation.h); 0 in the master's task list
uint32 epoch
