# One line of the rotating LMS200 (thesis 6.5.1): header.stamp = start of the line.
Header header
uint32 scan_id
uint32 line_index
# rotation angle beta at the start of the line (rad)
float64 rotation_angle
# rotation speed (rad/s) and line duration (s): the rotation during the line is compensated
float64 rotation_speed
float64 line_duration
float32 angle_min
float32 angle_increment
float32 range_max
float32[] ranges
float32[] intensities
