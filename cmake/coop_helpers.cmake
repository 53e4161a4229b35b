# Small helpers so every domain fragment reads the same way.
#
#   coop_library(<name> SOURCES ... [LIBS ...] [ROS])   shared library, installed
#   coop_node(<name> SOURCES ... [LIBS ...])           executable in lib/coop_mapping
#   coop_gtest(<name> SOURCES ... [LIBS ...])          catkin gtest (make tests / run_tests)
#   coop_rostest(<file.test> [ARGS a:=b] [DEPENDENCIES targets])   rostest on a .test file
#   coop_bench(<name> SOURCES ... [LIBS ...])          Google Benchmark executable bench_<name>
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

function(coop_gtest name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  if(CATKIN_ENABLE_TESTING)
    catkin_add_gtest(${name} ${A_SOURCES})
    if(TARGET ${name})
      _coop_common(${name})
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/common)
      add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
      # catkin's Debian build links gtest without its main().
      target_link_libraries(${name} ${A_LIBS} gtest_main)
    endif()
  endif()
endfunction()

# A gtest executable that runs as a test node inside a rostest (not run on its own).
function(coop_rostest_gtest name)
  cmake_parse_arguments(A "" "TEST" "SOURCES;LIBS" ${ARGN})
  if(CATKIN_ENABLE_TESTING)
    find_package(rostest REQUIRED)
    add_rostest_gtest(${name} ${A_TEST} ${A_SOURCES})
    if(TARGET ${name})
      _coop_common(${name})
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/common)
      add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
      target_link_libraries(${name} ${A_LIBS} ${catkin_LIBRARIES})
    endif()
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
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT benchmark_FOUND)
    message(STATUS "Google Benchmark not found: bench_${name} skipped")
    return()
  endif()
  add_executable(bench_${name} ${A_SOURCES} ${PROJECT_SOURCE_DIR}/bench/bench_main.cpp)
  _coop_common(bench_${name})
  target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  add_dependencies(bench_${name} ${PROJECT_NAME}_generate_messages_cpp)
  target_link_libraries(bench_${name} ${A_LIBS} benchmark::benchmark)
  set_target_properties(bench_${name} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/lib/${PROJECT_NAME}/bench)
  set(COOP_BENCH_TARGETS "${COOP_BENCH_TARGETS};bench_${name}" CACHE INTERNAL "")
endfunction()

# Includes cmake/<domain>.cmake when it exists (domains land issue by issue).
macro(coop_domain domain)
  if(EXISTS ${PROJECT_SOURCE_DIR}/cmake/${domain}.cmake)
    include(${PROJECT_SOURCE_DIR}/cmake/${domain}.cmake)
  endif()
endmacro()
