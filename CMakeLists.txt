cmake_minimum_required(VERSION 3.16)
project(coop_mapping)

# ---------------------------------------------------------------------------------------
# Build type and warnings. Release by default (benchmarks and scenarios are timed).
# ---------------------------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Our code compiles warning-free; third-party headers are included as SYSTEM below.
set(COOP_WARNINGS -Wall -Wextra -Werror -Wno-unused-parameter)

# What the code includes (tf2_geometry_msgs: tf2/utils.h's getYaw of a message).
find_package(catkin REQUIRED COMPONENTS
  roscpp roslib xmlrpcpp rosbag std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs
  visualization_msgs rosgraph_msgs tf2 tf2_ros tf2_geometry_msgs message_filters topic_tools
  cv_bridge nodelet pluginlib diagnostic_updater diagnostic_msgs message_generation)

find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(PCL REQUIRED COMPONENTS common io kdtree search filters registration features surface)
find_package(octomap REQUIRED)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 QUIET)
find_package(benchmark QUIET)

# ---------------------------------------------------------------------------------------
# Messages and services for the whole system (msg/, srv/ are globbed).
# ---------------------------------------------------------------------------------------
add_message_files(DIRECTORY msg)
add_service_files(DIRECTORY srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs sensor_msgs nav_msgs)

catkin_package(
  INCLUDE_DIRS include
  CATKIN_DEPENDS roscpp roslib xmlrpcpp rosbag std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs
    visualization_msgs rosgraph_msgs tf2 tf2_ros tf2_geometry_msgs message_filters topic_tools
    cv_bridge nodelet pluginlib diagnostic_updater diagnostic_msgs message_runtime
  DEPENDS EIGEN3 OpenCV PCL OCTOMAP urdfdom YAML_CPP
)

include_directories(include)
include_directories(SYSTEM
  ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS}
  ${OCTOMAP_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS} ${YAML_CPP_INCLUDE_DIR})
add_definitions(${PCL_DEFINITIONS})

include(cmake/coop_helpers.cmake)

# ---------------------------------------------------------------------------------------
# One fragment per domain (cmake/<domain>.cmake): ROS-free library, its ROS glue, nodes,
# gtests, rostests and benchmarks. Order matters where a domain links an earlier one.
# ---------------------------------------------------------------------------------------
include(cmake/common.cmake)
include(cmake/protocol.cmake)
include(cmake/sim.cmake)
include(cmake/exploration.cmake)
include(cmake/navigation.cmake)
include(cmake/features.cmake)
include(cmake/slam.cmake)
include(cmake/rosi.cmake)
include(cmake/allocation.cmake)
include(cmake/fusion.cmake)
include(cmake/strategy_sim.cmake)
include(cmake/eval.cmake)
include(cmake/scenario.cmake)
include(cmake/nodelets.cmake)

# ---------------------------------------------------------------------------------------
# Install rules for what is not a target.
# ---------------------------------------------------------------------------------------
install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(PROGRAMS scripts/install_deps.sh scripts/machine_env.sh
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
catkin_install_python(PROGRAMS scripts/rviz_scenario.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
