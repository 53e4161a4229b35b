# scenario: the end-to-end run (issue 10) — report figures and pictures, the monitor node.
coop_library(coop_scenario
  SOURCES src/scenario/report.cpp
  LIBS ${OpenCV_LIBRARIES})

coop_gtest(test_scenario_report
  SOURCES test/unit/test_scenario_report.cpp
  LIBS coop_scenario)

coop_library(coop_ros_scenario ROS
  SOURCES src/ros/scenario_monitor.cpp
  LIBS coop_scenario coop_sim ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES} ${YAML_CPP_LIBRARIES}
    nlohmann_json::nlohmann_json)

coop_node(scenario_monitor
  SOURCES src/nodes/scenario_monitor_node.cpp
  LIBS coop_ros_scenario)

# The end-to-end run (issue 10): lab_20x20, 2 masters x 1 slave, every node of the scenario.
# Passed 3 times in a row on the 2-core machine loaded by builds (77-155 s wall each).
coop_rostest(test/integration/scenario_lab.test
  DEPENDENCIES scenario_monitor map_fusion master_explorer slave_agent rosi_capture rosi_sim
    odete_sim sim_clock coordinator robot_description_publisher ekf_slam)

# Multi-machine (issue 10): the same small run with every robot a host of its own (network
# namespaces, <machine> tags, roslaunch over SSH to a test-run sshd per host). Root + sshd +
# paramiko (scripts/install_deps.sh); a shell script that writes its own JUnit file.
if(CATKIN_ENABLE_TESTING)
  catkin_run_tests_target(multihost scenario_netns scenario_netns.xml
    COMMAND "bash ${PROJECT_SOURCE_DIR}/test/integration/scenario_netns.sh ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scenario_netns.xml"
    DEPENDENCIES scenario_monitor map_fusion master_explorer slave_agent rosi_capture rosi_sim
      odete_sim sim_clock coordinator robot_description_publisher)
endif()

# Replay (issue 10): a short recorded one-slave run (record.launch results:=true) replayed
# (replay.launch) through a second map_fusion gives the same model (points, voxels, mesh).
# Passed 3 times in a row on the loaded 2-core machine (60-160 s wall).
coop_rostest(test/integration/scenario_replay.test
  DEPENDENCIES map_fusion rosi_capture rosi_sim odete_sim sim_clock robot_description_publisher)

# Master failure (issue 10, thesis 3.2): lab_20x20, 2 x 1; master2 is killed while slave2 scans
# its task; master1 takes over, slave2's scan reaches fusion through master1, the run completes
# (coverage >= 0.95, every task of both masters, model error <= 5 cm). Passed 3 of 3 in a row
# on the loaded machine (97-254 s wall with start-up, load 22-33).
coop_rostest(test/integration/scenario_kill_master.test
  DEPENDENCIES scenario_monitor map_fusion master_explorer slave_agent rosi_capture rosi_sim
    odete_sim sim_clock coordinator robot_description_publisher ekf_slam)

# rviz render check (issue 10): the small run with rviz on a virtual display (xvfb), screenshots
# compared (scenario_rviz_{first,last}.png kept beside the JUnit file).
if(CATKIN_ENABLE_TESTING)
  catkin_run_tests_target(rviz scenario_rviz scenario_rviz.xml
    COMMAND "bash ${PROJECT_SOURCE_DIR}/test/integration/scenario_rviz.sh ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/scenario_rviz.xml"
    DEPENDENCIES scenario_monitor map_fusion master_explorer slave_agent rosi_capture rosi_sim
      odete_sim sim_clock coordinator robot_description_publisher ekf_slam)
endif()
