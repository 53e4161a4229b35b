# A slave's 3D range image (map ID 3) with its scanning position (position ID 3).
Header header
uint32 task_id
string slave
# scanning pose of the RoSi sensor frame in the map frame
geometry_msgs/Pose scan_pose
sensor_msgs/PointCloud2 cloud
