# sim (issue 3): simulated worlds, Odete2 / RoSi drivers, sim clock, record/replay.
coop_library(coop_sim
  SOURCES src/sim/world.cpp src/sim/raycast.cpp src/sim/world_auto.cpp
  LIBS ${OpenCV_LIBS} ${YAML_CPP_LIBRARIES})
target_compile_definitions(coop_sim PRIVATE
  COOP_WORLDS_DIR="${PROJECT_SOURCE_DIR}/config/worlds")

coop_gtest(test_sim_world
  SOURCES test/unit/test_sim_world.cpp
  LIBS coop_sim)
if(TARGET test_sim_world)
  target_compile_definitions(test_sim_world PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
