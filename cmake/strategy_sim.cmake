# strategy_sim (issue 11): the ROS-free cooperative-strategy simulator coop_sim and the evaluation.
coop_library(coop_strategy_sim
  SOURCES src/strategy_sim/simulator.cpp src/strategy_sim/steps_model.cpp
    src/strategy_sim/slave_phase.cpp src/strategy_sim/robots_model.cpp
    src/strategy_sim/robot_config.cpp src/strategy_sim/sim_network.cpp
  LIBS coop_sim coop_exploration coop_master_loop coop_allocation coop_protocol coop_common
    ${YAML_CPP_LIBRARIES} nlohmann_json::nlohmann_json
    opencv_core opencv_imgproc opencv_imgcodecs)

# A ROS-free command-line tool in lib/coop_mapping (CLI11 when found), installed:
#   strategy_sim_cli(<target> SOURCE <main.cpp> LIBS ... [OUTPUT_NAME <binary>])
function(strategy_sim_cli target)
  cmake_parse_arguments(A "" "SOURCE;OUTPUT_NAME" "LIBS" ${ARGN})
  add_executable(${target} ${A_SOURCE})
  target_compile_options(${target} PRIVATE ${COOP_WARNINGS})
  target_link_libraries(${target} ${A_LIBS})
  if(CLI11_FOUND)
    target_link_libraries(${target} CLI11::CLI11)
  endif()
  if(NOT A_OUTPUT_NAME)
    set(A_OUTPUT_NAME ${target})
  endif()
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${A_OUTPUT_NAME}
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME})
  install(TARGETS ${target} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endfunction()

# The CLI (not a ROS node). The target name coop_sim is the sim library's, hence coop_sim_cli.
strategy_sim_cli(coop_sim_cli SOURCE src/nodes/coop_sim_main.cpp LIBS coop_strategy_sim OUTPUT_NAME coop_sim)

coop_gtest(test_strategy_sim
  SOURCES test/unit/test_strategy_sim.cpp
  LIBS coop_strategy_sim
  DEFINITIONS COOP_SIM_BIN="$<TARGET_FILE:coop_sim_cli>"
  DEPENDS coop_sim_cli)

coop_bench(strategy_sim
  SOURCES bench/bench_strategy_sim.cpp
  LIBS coop_strategy_sim)

# Table 7.2 analogue: the stereo feature extractor at the capture positions of three
# experiments (feature_stability.h).
coop_library(coop_strategy_sim_features
  SOURCES src/strategy_sim/feature_stability.cpp
  LIBS coop_strategy_sim coop_features_eval coop_features coop_sim)
strategy_sim_cli(coop_feature_stability SOURCE src/nodes/coop_feature_stability_main.cpp
  LIBS coop_strategy_sim_features)
coop_gtest(test_strategy_sim_features
  SOURCES test/unit/test_strategy_sim_features.cpp
  LIBS coop_strategy_sim_features)

# The robots model (issue 17): the robots' own classes on the simulated kinematics.
coop_gtest(test_strategy_sim_robots
  SOURCES test/unit/test_strategy_sim_robots.cpp
  LIBS coop_strategy_sim
  DEFINITIONS COOP_SIM_BIN="$<TARGET_FILE:coop_sim_cli>"
  DEPENDS coop_sim_cli)
