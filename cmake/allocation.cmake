# allocation: slave task allocation (thesis 4.3.3, 5.5, 7.1.2) -- ROS-free library, gtests,
# benchmark. The slave_agent node is added below once its sources exist.
coop_library(coop_allocation
  SOURCES src/allocation/allocation.cpp src/allocation/baselines.cpp
          src/allocation/negotiation.cpp)

coop_gtest(test_allocation_strategies
  SOURCES test/unit/test_allocation_strategies.cpp
  LIBS coop_allocation)

coop_gtest(test_allocation_negotiation
  SOURCES test/unit/test_allocation_negotiation.cpp
  LIBS coop_allocation)

coop_gtest(test_allocation_baselines
  SOURCES test/unit/test_allocation_baselines.cpp
  LIBS coop_allocation)

coop_bench(allocation
  SOURCES bench/bench_allocation.cpp
  LIBS coop_allocation)

# ROS glue: pure conversions (own gtest) and the slave_agent node. The node plans with the
# exploration library's distance transform and path follower and talks through the
# coordinator client, so it is built only when those targets exist.
coop_library(coop_ros_allocation ROS
  SOURCES src/ros/allocation_conversions.cpp
  LIBS coop_allocation)

if(TARGET coop_exploration AND TARGET coop_ros_coordinator)
  coop_node(slave_agent
    SOURCES src/nodes/slave_agent_node.cpp src/ros/slave_agent.cpp
    LIBS coop_ros_allocation coop_exploration coop_ros_coordinator)
endif()

coop_gtest(test_allocation_conversions
  SOURCES test/unit/test_allocation_conversions.cpp
  LIBS coop_ros_allocation ${catkin_LIBRARIES})
