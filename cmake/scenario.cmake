# scenario: the end-to-end run (issue 10) — report figures and pictures, the monitor node.
coop_library(coop_scenario
  SOURCES src/scenario/report.cpp
  LIBS ${OpenCV_LIBRARIES})

coop_gtest(test_scenario_report
  SOURCES test/unit/test_scenario_report.cpp
  LIBS coop_scenario)
