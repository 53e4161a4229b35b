# strategy_sim (issue 11): the ROS-free cooperative-strategy simulator coop_sim and the evaluation.
coop_library(coop_strategy_sim
  SOURCES src/strategy_sim/simulator.cpp src/strategy_sim/sim_network.cpp
  LIBS coop_sim coop_exploration coop_allocation coop_protocol nlohmann_json::nlohmann_json
    opencv_core opencv_imgproc opencv_imgcodecs)

# The CLI (not a ROS node). The target name coop_sim is the sim library's, hence coop_sim_cli.
add_executable(coop_sim_cli src/nodes/coop_sim_main.cpp)
target_compile_options(coop_sim_cli PRIVATE ${COOP_WARNINGS})
target_link_libraries(coop_sim_cli coop_strategy_sim)
if(CLI11_FOUND)
  target_link_libraries(coop_sim_cli CLI11::CLI11)
endif()
set_target_properties(coop_sim_cli PROPERTIES OUTPUT_NAME coop_sim
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME})
install(TARGETS coop_sim_cli RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

coop_gtest(test_strategy_sim
  SOURCES test/unit/test_strategy_sim.cpp
  LIBS coop_strategy_sim)
if(TARGET test_strategy_sim)
  target_compile_definitions(test_strategy_sim PRIVATE COOP_SIM_BIN="$<TARGET_FILE:coop_sim_cli>")
  add_dependencies(test_strategy_sim coop_sim_cli)
endif()

coop_bench(strategy_sim
  SOURCES bench/bench_strategy_sim.cpp
  LIBS coop_strategy_sim)

# Table 7.2 analogue: the stereo feature extractor at the capture positions of three
# experiments (feature_stability.h).
if(TARGET coop_features)
  coop_library(coop_strategy_sim_features
    SOURCES src/strategy_sim/feature_stability.cpp
    LIBS coop_strategy_sim coop_features_eval coop_features coop_sim)
  add_executable(coop_feature_stability src/nodes/coop_feature_stability_main.cpp)
  target_compile_options(coop_feature_stability PRIVATE ${COOP_WARNINGS})
  target_link_libraries(coop_feature_stability coop_strategy_sim_features)
  if(CLI11_FOUND)
    target_link_libraries(coop_feature_stability CLI11::CLI11)
  endif()
  set_target_properties(coop_feature_stability PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME})
  install(TARGETS coop_feature_stability RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  coop_gtest(test_strategy_sim_features
    SOURCES test/unit/test_strategy_sim_features.cpp
    LIBS coop_strategy_sim_features)
endif()
