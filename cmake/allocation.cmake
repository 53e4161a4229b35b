# allocation: slave task allocation (thesis 4.3.3, 5.5, 7.1.2) -- ROS-free library, gtests,
# benchmark. The slave_agent node is added below once its sources exist.
coop_library(coop_allocation
  SOURCES src/allocation/allocation.cpp src/allocation/baselines.cpp
          src/allocation/negotiation.cpp)

coop_gtest(test_allocation_strategies
  SOURCES test/unit/test_allocation_strategies.cpp
  LIBS coop_allocation)

coop_gtest(test_allocation_negotiation
  SOURCES test/unit/test_allocation_negotiation.cpp
  LIBS coop_allocation)

coop_gtest(test_allocation_baselines
  SOURCES test/unit/test_allocation_baselines.cpp
  LIBS coop_allocation)

coop_bench(allocation
  SOURCES bench/bench_allocation.cpp
  LIBS coop_allocation)
