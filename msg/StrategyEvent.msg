# A cooperative-strategy event (thesis 5.4.2 / 5.4.3, Fig. 5.2) carried by a master's
# acknowledgement (Position id 1): every master applies it to its own strategy.
uint8 SUBAREA_RESERVED=0   # `robot` reserved sub-area `subarea` (subareas strategy)
uint8 SUBAREA_FINISHED=1   # `robot` finished sub-area `subarea` / its part (subareas, dynamic)
uint8 FEATURE_EXTRACTED=2  # `robot` extracted a natural feature at `position` (dynamic)
uint8 ROBOT_DOWN=3         # the coordinator declared `robot` down (3.2): release its share

uint8 type
string robot
# where the robot was (or the feature) when the event happened (the sender's map frame)
geometry_msgs/Point position
# sub-area index, -1 for none
int32 subarea
# the sender's clock when it happened
time stamp
