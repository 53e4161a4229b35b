# rosi: RoSi range capture (thesis 6.5, 5.3.2): ROS-free library, ROS glue, node, tests, bench.
coop_library(coop_rosi
  SOURCES src/rosi/range_image.cpp src/rosi/texture.cpp src/rosi/triangulation.cpp
          src/rosi/mesh_io.cpp src/rosi/geometric_features.cpp src/rosi/laser_detector.cpp
          src/rosi/synthetic_scene.cpp
  LIBS ${OpenCV_LIBS} ${PCL_LIBRARIES})

foreach(t geometry triangulation texture features laser_detector)
  coop_gtest(test_rosi_${t}
    SOURCES test/unit/test_rosi_${t}.cpp
    LIBS coop_rosi coop_common
    DEFINITIONS COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

coop_bench(rosi
  SOURCES bench/bench_rosi.cpp
  LIBS coop_rosi)

# ROS glue and the node.
coop_library(coop_ros_rosi ROS
  SOURCES src/ros/rosi_conversions.cpp src/ros/rosi_capture.cpp
  LIBS coop_rosi coop_ros_common coop_common)

coop_node(rosi_capture
  SOURCES src/nodes/rosi_capture_node.cpp
  LIBS coop_ros_rosi)

if(CATKIN_ENABLE_TESTING)
  coop_node(rosi_test_scanner
    SOURCES test/integration/rosi_test_scanner.cpp
    LIBS coop_rosi coop_ros_common)
endif()

coop_rostest_gtest(test_rosi_capture
  TEST test/integration/rosi_capture.test
  SOURCES test/integration/rosi_capture_test.cpp
  LIBS coop_rosi
  DEPENDS rosi_capture rosi_test_scanner)

coop_gtest(test_rosi_conversions
  SOURCES test/unit/test_rosi_conversions.cpp
  LIBS coop_ros_rosi)

# The same node on the simulated RoSi of the sim domain.
coop_rostest_gtest(test_rosi_sim_capture
  TEST test/integration/rosi_sim_capture.test
  SOURCES test/integration/rosi_sim_capture_test.cpp
  DEPENDS rosi_capture rosi_sim odete_sim sim_clock)
