# slam: EKF-SLAM with 3D point landmarks (thesis appendix A) and localization-only mode.
# ROS-free core library (Eigen + yaml-cpp).
coop_library(coop_slam
  SOURCES src/slam/models.cpp src/slam/ekf_slam.cpp src/slam/map_io.cpp
          src/slam/loop_simulation.cpp
  LIBS ${YAML_CPP_LIBRARIES})

coop_gtest(test_slam_ekf
  SOURCES test/unit/test_slam_ekf.cpp
  LIBS coop_slam)
