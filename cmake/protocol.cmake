# protocol: the responder message protocol of thesis 5.2.2 (ROS-free core), its ROS glue
# (coop_ros_coordinator: CoordinatorClient for every robot + the responder wrapper) and the
# coordinator node.
coop_library(coop_protocol
  SOURCES src/protocol/frame.cpp src/protocol/link.cpp src/protocol/responder.cpp
          src/protocol/endpoint.cpp src/protocol/edge_map.cpp)

coop_library(coop_ros_coordinator ROS
  SOURCES src/ros/coordinator_conversions.cpp src/ros/coordinator_client.cpp
          src/ros/coordinator_responder.cpp
  LIBS coop_protocol)

coop_node(coordinator
  SOURCES src/nodes/coordinator_node.cpp
  LIBS coop_ros_coordinator)

coop_gtest(test_protocol_frame
  SOURCES test/unit/test_protocol_frame.cpp
  LIBS coop_protocol)

coop_bench(protocol
  SOURCES bench/bench_protocol.cpp
  LIBS coop_ros_coordinator)

# A robot that only talks through the coordinator (tests, diagnosis).
coop_node(coordinator_echo
  SOURCES test/integration/coordinator_echo_node.cpp
  LIBS coop_ros_coordinator)

coop_rostest_gtest(test_coordinator_transfer
  TEST test/integration/coordinator_transfer.test
  SOURCES test/integration/coordinator_transfer_test.cpp
  LIBS coop_ros_coordinator
  DEPENDS coordinator)

coop_gtest(test_protocol_faults
  SOURCES test/unit/test_protocol_faults.cpp
  LIBS coop_protocol)

coop_gtest(test_protocol_edge_map
  SOURCES test/unit/test_protocol_edge_map.cpp
  LIBS coop_ros_coordinator)

coop_gtest(test_protocol_fuzz
  SOURCES test/unit/test_protocol_fuzz.cpp
  LIBS coop_ros_coordinator)

coop_rostest_gtest(test_coordinator_failover
  TEST test/integration/coordinator_failover.test
  SOURCES test/integration/coordinator_failover_test.cpp
  LIBS coop_ros_coordinator
  DEPENDS coordinator coordinator_echo)

# ROS measurement for make bench (scripts/bench_protocol.sh).
coop_node(coordinator_bench
  SOURCES test/integration/coordinator_bench_node.cpp
  LIBS coop_ros_coordinator)

# Multi-host test: robots as hosts in network namespaces, nftables cuts (root; fails loudly
# without ip/nft/root). A shell script that writes its own JUnit file.
if(CATKIN_ENABLE_TESTING)
  catkin_run_tests_target(multihost coordinator_netns coordinator_netns.xml
    COMMAND "bash ${PROJECT_SOURCE_DIR}/test/integration/coordinator_netns.sh ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/coordinator_netns.xml"
    DEPENDENCIES coordinator coordinator_echo)
endif()
