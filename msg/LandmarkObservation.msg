# One observed landmark (stereo features or RoSi features).
uint8 CLASS_UNKNOWN=0
uint8 CLASS_DOOR=1
uint8 CLASS_EXTINGUISHER=2
uint8 CLASS_DOOR_CORNER=3
uint8 CLASS_POINT=4
uint8 CLASS_ROBOT=5

# 0 = unknown (data association decides)
uint32 landmark_id
uint8 landmark_class
# 3D point in the sensor (camera) frame of header.frame_id
geometry_msgs/Point point
# the same point in the robot's base frame
geometry_msgs/Point point_base
# row-major 3x3 covariance of point_base
float64[9] covariance
# range / bearing / elevation relative to the robot (appendix A, eq. A.10-A.11)
float64 range
float64 bearing
float64 elevation
# visibility vis_j for eq. 4.3 (nearer = higher)
float64 visibility
# physical size estimate (m)
float64 width
float64 height
# bounding box in the left image (pixels)
int32 bbox_x
int32 bbox_y
int32 bbox_width
int32 bbox_height
# image corners (x, y pixels; z = disparity) of the feature
geometry_msgs/Point[] corners
