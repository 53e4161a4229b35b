# rosi: RoSi range capture (thesis 6.5, 5.3.2): ROS-free library, ROS glue, node, tests, bench.
coop_library(coop_rosi
  SOURCES src/rosi/range_image.cpp src/rosi/texture.cpp src/rosi/triangulation.cpp
          src/rosi/mesh_io.cpp src/rosi/geometric_features.cpp src/rosi/laser_detector.cpp
          src/rosi/synthetic_scene.cpp
  LIBS ${OpenCV_LIBS} ${PCL_LIBRARIES})

foreach(t geometry triangulation texture features laser_detector)
  coop_gtest(test_rosi_${t}
    SOURCES test/unit/test_rosi_${t}.cpp
    LIBS coop_rosi coop_common)
  if(TARGET test_rosi_${t})
    target_compile_definitions(test_rosi_${t} PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endforeach()

coop_bench(rosi
  SOURCES bench/bench_rosi.cpp
  LIBS coop_rosi)
