# Pose of another robot relative to the observer (visual detector Alg. 5.1 / laser detector 5.3.2)
Header header
string robot
geometry_msgs/Pose2D pose
float64[9] covariance
