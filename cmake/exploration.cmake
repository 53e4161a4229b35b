# exploration: occupancy grid, frontier regions, prospect values (eq. 4.1-4.7), master
# strategies (5.4) -- ROS-free library coop_exploration; the master_explorer node on top.
coop_library(coop_exploration
  SOURCES
    src/exploration/occupancy_grid.cpp
    src/exploration/distance_transform.cpp
    src/exploration/frontier.cpp
    src/exploration/prospect.cpp
    src/exploration/strategy.cpp
    src/exploration/planner.cpp
    src/exploration/path_follower.cpp
  LIBS opencv_core opencv_imgproc)

foreach(t grid frontier dt prospect strategy)
  coop_gtest(test_exploration_${t}
    SOURCES test/unit/test_exploration_${t}.cpp
    LIBS coop_exploration)
endforeach()

coop_bench(exploration
  SOURCES bench/bench_exploration.cpp
  LIBS coop_exploration opencv_core)

# ROS glue: pure message conversions (own gtest) and the master_explorer node.
coop_library(coop_ros_exploration ROS
  SOURCES src/ros/exploration_conversions.cpp
  LIBS coop_exploration)

coop_gtest(test_exploration_conversions
  SOURCES test/unit/test_exploration_conversions.cpp
  LIBS coop_ros_exploration ${catkin_LIBRARIES})

if(TARGET coop_ros_coordinator)
  coop_node(master_explorer
    SOURCES src/nodes/master_explorer_node.cpp src/ros/exploration_master_explorer.cpp
    LIBS coop_ros_exploration coop_ros_coordinator coop_allocation)
endif()
