# scenario: the end-to-end run (issue 10) — report figures and pictures, the monitor node.
coop_library(coop_scenario
  SOURCES src/scenario/report.cpp src/scenario/model_pictures.cpp
  LIBS ${OpenCV_LIBRARIES})

coop_gtest(test_scenario_report
  SOURCES test/unit/test_scenario_report.cpp
  LIBS coop_scenario)

coop_gtest(test_scenario_pictures
  SOURCES test/unit/test_scenario_pictures.cpp
  LIBS coop_scenario)

coop_library(coop_ros_scenario ROS
  SOURCES src/ros/scenario_monitor.cpp src/ros/launch_end.cpp
  LIBS coop_scenario coop_eval coop_sim ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES} ${YAML_CPP_LIBRARIES}
    nlohmann_json::nlohmann_json)

coop_node(scenario_monitor
  SOURCES src/nodes/scenario_monitor_node.cpp
  LIBS coop_ros_scenario)

# Every node of a scenario run: what the end-to-end tests depend on.
set(COOP_SCENARIO_NODES scenario_monitor map_fusion master_explorer slave_agent rosi_capture
  rosi_sim odete_sim sim_clock coordinator robot_description_publisher ekf_slam)

# A scenario test that is a shell script writing its own JUnit file:
# test/integration/<name>.sh <junit.xml>, run by `make run_tests` (catkin group <group>).
function(coop_scenario_script group name)
  if(CATKIN_ENABLE_TESTING)
    catkin_run_tests_target(${group} ${name} ${name}.xml
      COMMAND "bash ${PROJECT_SOURCE_DIR}/test/integration/${name}.sh ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${name}.xml"
      DEPENDENCIES ${COOP_SCENARIO_NODES})
  endif()
endfunction()

# The end-to-end run (issue 10): lab_20x20, 2 masters x 1 slave, every node of the scenario.
# Passed 3 times in a row on the 2-core machine loaded by builds (77-155 s wall each).
coop_rostest(test/integration/scenario_lab.test DEPENDENCIES ${COOP_SCENARIO_NODES})

# coop_sim's robots model and a perception-off two-master run choose the same first targets
# (issue 17, test/integration/sim_first_targets.py); the run ends once both are in.
coop_rostest(test/integration/sim_first_targets.test
  DEPENDENCIES ${COOP_SCENARIO_NODES} coop_sim_cli)

# Real buildings (issue 18): a rotated crop of willow (test/data/worlds), reachable coverage by
# the evaluator >= 0.95.
coop_rostest(test/integration/scenario_real_crop.test DEPENDENCIES ${COOP_SCENARIO_NODES} coop_nodelets)

# Multi-machine (issue 10): the same small run with every robot a host of its own (network
# namespaces, <machine> tags, roslaunch over SSH to a test-run sshd per host). Root + sshd +
# paramiko (scripts/install_deps.sh).
coop_scenario_script(multihost scenario_netns)

# Replay (issue 10): a short recorded one-slave run (record.launch results:=true) replayed
# (replay.launch) through a second map_fusion gives the same model (points, voxels, mesh).
# Passed 3 times in a row on the loaded 2-core machine (60-160 s wall).
coop_rostest(test/integration/scenario_replay.test
  DEPENDENCIES map_fusion rosi_capture rosi_sim odete_sim sim_clock robot_description_publisher)

# Master failure (issue 10, thesis 3.2): lab_20x20, 2 x 1; master2 is killed while slave2 scans
# its task; master1 takes over, slave2's scan reaches fusion through master1, the run completes
# (coverage >= 0.95, every task of both masters, model error <= 5 cm). Passed 3 of 3 in a row
# on the loaded machine (97-254 s wall with start-up, load 22-33).
coop_rostest(test/integration/scenario_kill_master.test DEPENDENCIES ${COOP_SCENARIO_NODES})
# The same with master1 (the map-frame anchor) killed: master2 takes over slave1 and finishes.
# The slave's positions now go to the surviving master too (SlaveTaskExecutor::
# positionRecipients); passed 7 of 7 runs on the loaded machine (185-295 s sim).
coop_rostest(test/integration/scenario_kill_master1.test DEPENDENCIES ${COOP_SCENARIO_NODES})

# Slave failure (issue 10, thesis 4.3.3): lab_20x20, 1 master x 2 slaves; the first slave on
# its way to / scanning a task is killed; the survivor takes the task over (its first plan
# fails "no path" beside the dead body; slave_agent retries it) and the run completes.
# Passed 3 of 3 in a row on the loaded machine (75-140 s wall, load 13-16).
coop_rostest(test/integration/scenario_kill_slave.test DEPENDENCIES ${COOP_SCENARIO_NODES})

# rviz render check (issue 10): the small run with rviz on a virtual display (xvfb), screenshots
# compared (scenario_rviz_{first,last}.png kept beside the JUnit file).
coop_scenario_script(rviz scenario_rviz)

# sim_clock's /clock subscriber count in the scenario launch files = the nodes they start
# (loads the launch files only; no node runs).
coop_rostest(test/integration/launch_clock_count.test)
