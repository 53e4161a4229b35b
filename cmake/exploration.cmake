# exploration: occupancy grid, frontier regions, prospect values (eq. 4.1-4.7), master
# strategies (5.4) -- ROS-free library coop_exploration; the master's exploration loop
# (Figs. 4.6 / 4.7) in coop_master_loop; the master_explorer node on top.
coop_library(coop_exploration
  SOURCES
    src/exploration/occupancy_grid.cpp
    src/exploration/distance_transform.cpp
    src/exploration/frontier.cpp
    src/exploration/prospect.cpp
    src/exploration/strategy.cpp
    src/exploration/planner.cpp
    src/exploration/path_follower.cpp
    src/exploration/path_centring.cpp
    src/exploration/view_planner.cpp
    src/exploration/master_scan_planning.cpp
  LIBS opencv_core opencv_imgproc)

# The master's loop (Figs. 4.6 / 4.7) on top of exploration and allocation (Alg. 5.1 for the
# centralized task lists): its own library, as coop_allocation's slave executor needs
# coop_exploration's grids.
coop_library(coop_master_loop
  SOURCES src/exploration/master_exploration_loop.cpp
  LIBS coop_exploration coop_allocation coop_navigation)

foreach(t grid frontier dt prospect strategy follower view_planner)
  coop_gtest(test_exploration_${t}
    SOURCES test/unit/test_exploration_${t}.cpp
    LIBS coop_exploration)
endforeach()

# the master loop with scripted inputs on small built grids
coop_gtest(test_master_exploration_loop
  SOURCES test/unit/test_master_exploration_loop.cpp
  LIBS coop_master_loop)

coop_bench(exploration
  SOURCES bench/bench_exploration.cpp
  LIBS coop_exploration opencv_core)

# ROS glue: pure message conversions (own gtest) and the master_explorer node.
coop_library(coop_ros_exploration ROS
  SOURCES src/ros/exploration_conversions.cpp src/ros/log_sink.cpp
  LIBS coop_master_loop)

coop_gtest(test_exploration_conversions
  SOURCES test/unit/test_exploration_conversions.cpp
  LIBS coop_ros_exploration ${catkin_LIBRARIES})

# The node class in a library: the executable and the nodelet (cmake/nodelets.cmake) share it.
coop_library(coop_ros_master_explorer ROS
  SOURCES src/ros/exploration_master_explorer.cpp src/ros/master_explorer_params.cpp
          src/ros/robot_pose_source.cpp
  LIBS coop_ros_exploration coop_ros_coordinator coop_allocation coop_common)
coop_node(master_explorer
  SOURCES src/nodes/master_explorer_node.cpp
  LIBS coop_ros_master_explorer)

# rostests on the simulated worlds, against the sim drivers and the coordinator node.
set(_explore_rt_deps master_explorer odete_sim sim_clock coordinator robot_description_publisher)
coop_rostest_gtest(exploration_team_test
  TEST test/integration/exploration_corridor.test
  SOURCES test/integration/exploration_team_test.cpp
  LIBS coop_sim
  DEPENDS ${_explore_rt_deps})
# a slave's FAILED acknowledgement marks the master's task failed (test node = slave1)
coop_rostest_gtest(exploration_failed_task_test
  TEST test/integration/exploration_failed_task.test
  SOURCES test/integration/exploration_failed_task_test.cpp
  LIBS coop_ros_coordinator
  DEPENDS ${_explore_rt_deps})
coop_rostest(test/integration/exploration_two_masters.test DEPENDENCIES exploration_team_test)
coop_rostest(test/integration/exploration_master_failure.test DEPENDENCIES exploration_team_test)
