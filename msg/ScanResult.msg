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
# range-image layout of `cloud` (thesis 6.5.3) when the cloud holds only the valid points of an
# image_height (scan lines) x image_width (points per line) range image, row-major: bit k % 8
# of image_mask[k / 8] is set when cell k holds the cloud's next point. map_fusion rebuilds the
# image and triangulates it in its scan order (Fig. 6.28). Empty image_mask: no layout (an
# organized cloud, height > 1, carries its own).
uint32 image_width
uint32 image_height
uint8[] image_mask
