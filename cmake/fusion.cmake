# fusion: map fusion of thesis 6.5.4 / 7.3 (ROS-free library coop_fusion: transform by the
# scanning pose, registration, fast OctoMap insertion, global cloud/mesh/grid, exports, model
# error) and the map_fusion node.
find_package(Threads REQUIRED)

coop_library(coop_fusion
  SOURCES
    src/fusion/scan.cpp
    src/fusion/grid.cpp
    src/fusion/fast_octomap.cpp
    src/fusion/registration.cpp
    src/fusion/map_fusion.cpp
    src/fusion/mesh_unorganized.cpp
    src/fusion/model_error.cpp
    src/fusion/synthetic_room.cpp
  LIBS coop_common ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES} ${OpenCV_LIBS} ${YAML_CPP_LIBRARIES}
    Threads::Threads)
# GCC 12 reports a false -Warray-bounds inside Eigen's SSE cross product instantiated by PCL's
# GICP headers (not our code); silence it for that one file only.
set_source_files_properties(src/fusion/registration.cpp PROPERTIES COMPILE_OPTIONS
  -Wno-array-bounds)

coop_gtest(test_fusion_core
  SOURCES test/unit/test_fusion_core.cpp
  LIBS coop_fusion)

coop_gtest(test_fusion_exports
  SOURCES test/unit/test_fusion_exports.cpp
  LIBS coop_fusion)

# The per-scan mesh (Fig. 6.28) against rosi::triangulate and pcl::OrganizedFastMesh.
coop_gtest(test_fusion_mesh
  SOURCES test/unit/test_fusion_mesh.cpp
  LIBS coop_fusion coop_rosi)

coop_bench(fusion
  SOURCES bench/bench_fusion.cpp
  LIBS coop_fusion)

# ROS glue (conversions + node class) and the node.
coop_library(coop_fusion_ros ROS
  SOURCES src/ros/fusion_conversions.cpp src/ros/fusion_node.cpp
  LIBS coop_fusion)

coop_node(map_fusion
  SOURCES src/nodes/map_fusion_node.cpp
  LIBS coop_fusion_ros)

coop_gtest(test_fusion_conversions
  SOURCES test/unit/test_fusion_conversions.cpp
  LIBS coop_fusion_ros)

coop_rostest_gtest(test_fusion_node
  TEST test/integration/fusion_node.test
  SOURCES test/integration/fusion_node_test.cpp
  LIBS coop_fusion_ros
  DEPENDS map_fusion)
