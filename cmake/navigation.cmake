# navigation: path-following supervision (progress, stuck, blocked-replan, back-off, time
# budget) on top of the exploration library's path follower -- ROS-free library, gtest. The
# slave_agent uses it (and the master can, with its own parameter set).
coop_library(coop_navigation
  SOURCES src/navigation/navigation_supervisor.cpp src/navigation/obstacle_memory.cpp
  LIBS coop_exploration)

coop_gtest(test_navigation_supervisor
  SOURCES test/unit/test_navigation_supervisor.cpp
  LIBS coop_navigation)

coop_gtest(test_navigation_obstacle_memory
  SOURCES test/unit/test_navigation_obstacle_memory.cpp
  LIBS coop_navigation)
