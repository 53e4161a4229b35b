# common: ROS-free robot description loader, robot names, the map_server loader + the ROS glue
# shared by every node.
coop_library(coop_common
  SOURCES src/common/robot_model.cpp src/common/robot_names.cpp src/common/map_server.cpp
  LIBS ${urdfdom_LIBRARIES} ${OpenCV_LIBS} ${YAML_CPP_LIBRARIES})

coop_library(coop_ros_common ROS
  SOURCES src/ros/robot_description_publisher.cpp src/ros/static_tf.cpp
  LIBS coop_common)

coop_node(robot_description_publisher
  SOURCES src/nodes/robot_description_publisher_node.cpp
  LIBS coop_ros_common)

coop_gtest(test_robot_model
  SOURCES test/unit/test_robot_model.cpp
  LIBS coop_common
  DEFINITIONS COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

coop_gtest(test_robot_names
  SOURCES test/unit/test_robot_names.cpp
  LIBS coop_common)

coop_gtest(test_map_server
  SOURCES test/unit/test_map_server.cpp
  LIBS coop_common)

coop_rostest_gtest(test_robot_description_tf
  TEST test/integration/robot_description.test
  SOURCES test/integration/robot_description_tf_test.cpp
  LIBS coop_common)
