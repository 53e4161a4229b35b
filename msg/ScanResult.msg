# A slave's 3D range image (map ID 3) with its scanning position (position ID 3).
Header header
uint32 task_id
string slave
# scanning pose of the RoSi sensor frame in the map frame
geometry_msgs/Pose scan_pose
sensor_msgs/PointCloud2 cloud
# owner of the task (Task.master): with task_id the task's identity (map_fusion fuses it once,
# the scenario monitor counts it once, whichever slave scanned it and whichever master relayed
# it after a takeover); empty = unknown (map_fusion falls back to the relaying topic's master)
string master
