# One landmark of the feature-based map (thesis 3.4.2, appendix A).
uint32 id
# LandmarkObservation.CLASS_*
uint8 landmark_class
geometry_msgs/Point position
# row-major 3x3 covariance
float64[9] covariance
uint32 times_observed
