# slam: EKF-SLAM with 3D point landmarks (thesis appendix A) and localization-only mode.
# ROS-free core library (Eigen + yaml-cpp).
coop_library(coop_slam
  SOURCES src/slam/models.cpp src/slam/ekf_slam.cpp src/slam/map_io.cpp
          src/slam/loop_simulation.cpp
  LIBS coop_common ${YAML_CPP_LIBRARIES} ${OpenCV_LIBRARIES})

coop_gtest(test_slam_ekf
  SOURCES test/unit/test_slam_ekf.cpp
  LIBS coop_slam)

coop_bench(slam
  SOURCES bench/bench_slam.cpp
  LIBS coop_slam
  DEFINITIONS COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# ROS glue: conversions + the ekf_slam node.
coop_library(coop_ros_slam ROS
  SOURCES src/ros/slam_conversions.cpp src/ros/slam_ekf_node.cpp
  LIBS coop_slam coop_common)

coop_node(ekf_slam
  SOURCES src/nodes/ekf_slam_node.cpp
  LIBS coop_ros_slam)

coop_gtest(test_slam_conversions
  SOURCES test/unit/test_slam_conversions.cpp
  LIBS coop_ros_slam ${catkin_LIBRARIES})

# Offline filter over a rosbag (rosbag C++ API) + its CLI.
coop_library(coop_ros_slam_offline ROS
  SOURCES src/ros/slam_offline.cpp src/ros/slam_offline_cli.cpp
  LIBS coop_ros_slam nlohmann_json::nlohmann_json)

coop_node(ekf_offline
  SOURCES src/nodes/ekf_offline_node.cpp
  LIBS coop_ros_slam_offline)

coop_gtest(test_slam_offline
  SOURCES test/unit/test_slam_offline.cpp
  LIBS coop_ros_slam_offline ${catkin_LIBRARIES}
  DEFINITIONS COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# rostests: the node on a simulated master loop (SLAM) and in localization-only mode.
coop_rostest_gtest(test_slam_loop
  TEST test/integration/slam_loop.test
  SOURCES test/integration/slam_loop_test.cpp
  LIBS coop_ros_slam
  DEPENDS ekf_slam)
coop_rostest(test/integration/slam_localization.test DEPENDENCIES test_slam_loop ekf_slam)
