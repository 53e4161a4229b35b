# Edge map (map ID 0, Table 5.1; thesis 5.2.1): the local 2D map as obstacle edges plus the
# scanning position from which they were seen. The receiver reconstructs free space by
# ray casting from scan_pose to every edge point (and to every free_end point).
Header header
float32 resolution
# scanning position (position ID 3)
geometry_msgs/Pose2D scan_pose
float32 sensor_range
# obstacle edge points (map frame, metres)
geometry_msgs/Point32[] obstacles
# ends of rays that hit nothing within sensor_range (free up to there)
geometry_msgs/Point32[] free_ends
