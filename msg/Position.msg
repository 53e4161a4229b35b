# Payload of every position transmission (Table 5.2), carried by ProtocolMessage.
# id 0 actual position, 1 master destination (acknowledgement), 2 slave destination (command),
# 3 scanning position. Commands and reservations name the tasks they concern.
Header header
geometry_msgs/Pose2D pose
Task[] tasks
# id 1 (a master's acknowledgement): its strategy events, and release = it holds no target now
StrategyEvent[] events
bool release
