# eval (issues 17, 18, 19): the independent evaluator against the true floor plan (reachable
# area, coverage and overlap of robot grids, wall completeness, model error), the CLI
# model_eval, and their gtests (doc/eval.md).
coop_library(coop_eval
  SOURCES src/eval/model_eval.cpp src/eval/scan_sim.cpp
  LIBS coop_sim coop_fusion ${PCL_LIBRARIES} ${OpenCV_LIBS} nlohmann_json::nlohmann_json)

add_executable(model_eval src/nodes/model_eval_main.cpp)
target_compile_options(model_eval PRIVATE ${COOP_WARNINGS})
target_link_libraries(model_eval coop_eval coop_common CLI11::CLI11 nlohmann_json::nlohmann_json ${PCL_LIBRARIES})
set_target_properties(model_eval PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME})
install(TARGETS model_eval RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

coop_gtest(test_eval
  SOURCES test/unit/test_eval.cpp
  LIBS coop_eval nlohmann_json::nlohmann_json
  DEFINITIONS MODEL_EVAL_BIN="$<TARGET_FILE:model_eval>"
  DEPENDS model_eval)
