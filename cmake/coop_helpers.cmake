# Small helpers so every domain fragment reads the same way.
#
#   coop_library(<name> SOURCES ... [LIBS ...] [ROS])   shared library, installed
#   coop_node(<name> SOURCES ... [LIBS ...])           executable in lib/coop_mapping
#   coop_gtest(<name> SOURCES ... [LIBS ...] [DEFINITIONS ...] [DEPENDS targets])
#                                                      catkin gtest (make tests / run_tests)
#   coop_rostest_gtest(<name> TEST <file.test> SOURCES ... [LIBS ...] [DEFINITIONS ...]
#                      [DEPENDS targets])              gtest node of a rostest
#   coop_rostest(<file.test> [ARGS a:=b] [DEPENDENCIES targets])   rostest on a .test file
#   coop_bench(<name> SOURCES ... [LIBS ...] [DEFINITIONS ...])  Google Benchmark bench_<name>
#
# A target marked ROS (or any node/test) waits for the generated message headers.

set(COOP_BENCH_TARGETS "" CACHE INTERNAL "benchmark executables")

function(_coop_common target)
  target_compile_options(${target} PRIVATE ${COOP_WARNINGS})
endfunction()

function(coop_library name)
  cmake_parse_arguments(A "ROS" "" "SOURCES;LIBS" ${ARGN})
  add_library(${name} ${A_SOURCES})
  _coop_common(${name})
  target_link_libraries(${name} ${A_LIBS})
  if(A_ROS)
    add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
    target_link_libraries(${name} ${catkin_LIBRARIES})
  endif()
  install(TARGETS ${name}
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
endfunction()

function(coop_node name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  _coop_common(${name})
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
  target_link_libraries(${name} ${A_LIBS} ${catkin_LIBRARIES})
  install(TARGETS ${name}
    RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endfunction()

# gtests (catkin's Debian gtest; scripts/install_deps.sh installs it): a missing gtest is a
# configure error, not a silently smaller test suite.
if(CATKIN_ENABLE_TESTING AND NOT GTEST_FOUND)
  message(FATAL_ERROR "gtest not found (Debian packages libgtest-dev googletest)")
endif()

# Options every test target takes: DEFINITIONS (compile definitions, e.g. the test data's
# COOP_SOURCE_DIR) and DEPENDS (targets built first: the nodes a rostest runs against).
function(_coop_test_target name)
  cmake_parse_arguments(A "" "" "LIBS;DEFINITIONS;DEPENDS" ${ARGN})
  _coop_common(${name})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/common)
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS} ${A_DEPENDS})
  target_link_libraries(${name} ${A_LIBS})
  if(A_DEFINITIONS)
    target_compile_definitions(${name} PRIVATE ${A_DEFINITIONS})
  endif()
endfunction()

function(coop_gtest name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS;DEFINITIONS;DEPENDS" ${ARGN})
  if(CATKIN_ENABLE_TESTING)
    catkin_add_gtest(${name} ${A_SOURCES})
    # catkin's Debian build links gtest without its main().
    _coop_test_target(${name} LIBS ${A_LIBS} gtest_main DEFINITIONS ${A_DEFINITIONS} DEPENDS ${A_DEPENDS})
  endif()
endfunction()

# A gtest executable that runs as a test node inside a rostest (not run on its own).
function(coop_rostest_gtest name)
  cmake_parse_arguments(A "" "TEST" "SOURCES;LIBS;DEFINITIONS;DEPENDS" ${ARGN})
  if(CATKIN_ENABLE_TESTING)
    find_package(rostest REQUIRED)
    add_rostest_gtest(${name} ${A_TEST} ${A_SOURCES})
    _coop_test_target(${name} LIBS ${A_LIBS} ${catkin_LIBRARIES} DEFINITIONS ${A_DEFINITIONS}
      DEPENDS ${A_DEPENDS})
  endif()
endfunction()

# ARGS: roslaunch args for the .test file; the same file may be registered again with others.
function(coop_rostest file)
  cmake_parse_arguments(A "" "" "DEPENDENCIES;ARGS" ${ARGN})
  if(CATKIN_ENABLE_TESTING)
    find_package(rostest REQUIRED)
    if(A_ARGS)
      add_rostest(${file} ARGS ${A_ARGS} DEPENDENCIES ${A_DEPENDENCIES})
    else()
      add_rostest(${file} DEPENDENCIES ${A_DEPENDENCIES})
    endif()
  endif()
endfunction()

function(coop_bench name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS;DEFINITIONS" ${ARGN})
  if(NOT benchmark_FOUND)
    message(STATUS "Google Benchmark not found: bench_${name} skipped")
    return()
  endif()
  add_executable(bench_${name} ${A_SOURCES} ${PROJECT_SOURCE_DIR}/bench/bench_main.cpp)
  _coop_common(bench_${name})
  target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  add_dependencies(bench_${name} ${PROJECT_NAME}_generate_messages_cpp)
  target_link_libraries(bench_${name} ${A_LIBS} benchmark::benchmark)
  if(A_DEFINITIONS)
    target_compile_definitions(bench_${name} PRIVATE ${A_DEFINITIONS})
  endif()
  set_target_properties(bench_${name} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME}/bench)
  set(COOP_BENCH_TARGETS "${COOP_BENCH_TARGETS};bench_${name}" CACHE INTERNAL "")
endfunction()
