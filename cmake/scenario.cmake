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
