# sim (issue 3): simulated worlds, Odete2 / RoSi drivers, sim clock, record/replay.
coop_library(coop_sim
  SOURCES src/sim/world.cpp src/sim/raycast.cpp src/sim/world_auto.cpp
    src/sim/diff_drive.cpp src/sim/lms200.cpp src/sim/robot_shape.cpp
    src/sim/renderer.cpp src/sim/rosi_scanner.cpp src/sim/world_info.cpp
  LIBS coop_common ${OpenCV_LIBS} ${YAML_CPP_LIBRARIES} ${urdfdom_LIBRARIES})

coop_library(coop_sim_ros ROS
  SOURCES src/ros/sim_common.cpp src/ros/sim_odete.cpp src/ros/sim_clock.cpp src/ros/sim_rosi.cpp
  LIBS coop_sim coop_ros_common)

coop_node(odete_sim SOURCES src/nodes/odete_sim_node.cpp LIBS coop_sim_ros)
coop_node(sim_clock SOURCES src/nodes/sim_clock_node.cpp LIBS coop_sim_ros)
coop_node(rosi_sim SOURCES src/nodes/rosi_sim_node.cpp LIBS coop_sim_ros)
coop_node(sim_world_info SOURCES src/nodes/sim_world_info_node.cpp LIBS coop_sim)

coop_gtest(test_sim_world
  SOURCES test/unit/test_sim_world.cpp
  LIBS coop_sim
  DEFINITIONS COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# features: auto / starts: auto at any angle and on real maps (issue 18; test/data/worlds).
coop_gtest(test_sim_world_auto
  SOURCES test/unit/test_sim_world_auto.cpp
  LIBS coop_sim
  DEFINITIONS COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
coop_gtest(test_sim_models
  SOURCES test/unit/test_sim_models.cpp
  LIBS coop_sim
  DEFINITIONS COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
coop_gtest(test_sim_render
  SOURCES test/unit/test_sim_render.cpp
  LIBS coop_sim
  DEFINITIONS COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
coop_gtest(test_sim_rosi
  SOURCES test/unit/test_sim_rosi.cpp
  LIBS coop_sim
  DEFINITIONS COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

coop_bench(sim
  SOURCES bench/bench_sim.cpp
  LIBS coop_sim)

# rostests (the drivers in namespaces, with sim_clock).
coop_rostest_gtest(test_sim_driver
  TEST test/integration/sim_driver.test
  SOURCES test/integration/sim_driver_test.cpp
  LIBS coop_sim)
coop_rostest_gtest(test_sim_two_robots
  TEST test/integration/sim_two_robots.test
  SOURCES test/integration/sim_two_robots_test.cpp)
# The same test node with slave1 starting inside master1's body: master1 backs out of it.
coop_rostest(test/integration/sim_collision.test DEPENDENCIES test_sim_two_robots odete_sim sim_clock)
coop_rostest_gtest(test_sim_rosi_node
  TEST test/integration/sim_rosi.test
  SOURCES test/integration/sim_rosi_test.cpp)
coop_rostest_gtest(test_sim_record_replay
  TEST test/integration/sim_record_replay.test
  SOURCES test/integration/sim_record_replay_test.cpp)
# sim_clock lock-step (~heartbeat_topics): holds for a silent heartbeat, resumes after
# ~heartbeat_timeout (python test node). Passed 3 of 3 on the loaded 2-core machine.
coop_rostest(test/integration/sim_clock_lockstep.test DEPENDENCIES sim_clock)
