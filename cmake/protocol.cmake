# protocol: the responder message protocol of thesis 5.2.2 (ROS-free core).
coop_library(coop_protocol
  SOURCES src/protocol/frame.cpp)

coop_gtest(test_protocol_frame
  SOURCES test/unit/test_protocol_frame.cpp
  LIBS coop_protocol)

coop_bench(protocol
  SOURCES bench/bench_protocol.cpp
  LIBS coop_protocol)
