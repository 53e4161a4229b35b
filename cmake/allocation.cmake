# allocation: slave task allocation (thesis 4.3.3, 5.5, 7.1.2) and the slave's task executor
# (plans on the exploration grid, drives with the navigation supervisor) -- ROS-free library,
# gtests, benchmark; the slave_agent node on top.
coop_library(coop_allocation
  SOURCES src/allocation/allocation.cpp src/allocation/baselines.cpp
          src/allocation/negotiation.cpp src/allocation/scan_heading.cpp
          src/allocation/slave_task_executor.cpp
  LIBS coop_navigation coop_exploration)

coop_gtest(test_allocation_strategies
  SOURCES test/unit/test_allocation_strategies.cpp
  LIBS coop_allocation)

coop_gtest(test_allocation_negotiation
  SOURCES test/unit/test_allocation_negotiation.cpp
  LIBS coop_allocation)

coop_gtest(test_slave_task_executor
  SOURCES test/unit/test_slave_task_executor.cpp
  LIBS coop_allocation)

coop_gtest(test_allocation_baselines
  SOURCES test/unit/test_allocation_baselines.cpp
  LIBS coop_allocation)

coop_bench(allocation
  SOURCES bench/bench_allocation.cpp
  LIBS coop_allocation)

# ROS glue: pure conversions (own gtest) and the slave_agent node (the wiring of
# SlaveTaskExecutor: parameters, topics, tf, the coordinator client).
coop_library(coop_ros_allocation ROS
  SOURCES src/ros/allocation_conversions.cpp
  LIBS coop_allocation coop_ros_exploration)

# The node class in a library: the executable and the nodelet (cmake/nodelets.cmake) share it.
coop_library(coop_ros_slave_agent ROS
  SOURCES src/ros/slave_agent.cpp src/ros/allocation_localization.cpp
  LIBS coop_ros_allocation coop_ros_exploration coop_exploration coop_ros_coordinator coop_common)
coop_node(slave_agent
  SOURCES src/nodes/slave_agent_node.cpp
  LIBS coop_ros_slave_agent)

coop_gtest(test_allocation_conversions
  SOURCES test/unit/test_allocation_conversions.cpp
  LIBS coop_ros_allocation ${catkin_LIBRARIES})

# rostests: a test node plays master1 for three simulated slaves in lab_20x20, against the
# simulated drivers, RoSi capture and the coordinator.
set(_alloc_rt_deps slave_agent odete_sim sim_clock coordinator robot_description_publisher
  rosi_sim rosi_capture)
# The distributed split with an idle-slave handover (4.3.3).
coop_rostest_gtest(slave_agent_team_test
  TEST test/integration/slave_agent_team.test
  SOURCES test/integration/slave_agent_team_test.cpp
  LIBS coop_allocation coop_ros_coordinator coop_sim
  DEPENDS ${_alloc_rt_deps})
# Centralized lists (Alg. 5.2 by the master) and a slave killed mid-list (its open tasks done
# by the others).
coop_rostest(test/integration/slave_agent_centralized.test DEPENDENCIES slave_agent_team_test)
coop_rostest(test/integration/slave_agent_kill.test DEPENDENCIES slave_agent_team_test)
# Retries (issue 10 robustness): one slave; a place unreachable in the first grid is tried
# again after a map update and scanned, one unreachable in every grid is given up after
# max_task_attempts and reported FAILED.
coop_rostest_gtest(slave_agent_retry_test
  TEST test/integration/slave_agent_retry.test
  SOURCES test/integration/slave_agent_retry_test.cpp
  LIBS coop_ros_coordinator coop_sim
  DEPENDS ${_alloc_rt_deps})
# EKF localization-only mode (ekf_slam on odometry + RoSi features against the master's
# feature map) of one slave with noisy odometry, from robot_slave.launch.
coop_rostest_gtest(slave_agent_localization_test
  TEST test/integration/slave_agent_localization.test
  SOURCES test/integration/slave_agent_localization_test.cpp
  LIBS coop_ros_coordinator coop_sim coop_slam coop_common
  DEPENDS ${_alloc_rt_deps} ekf_slam)
