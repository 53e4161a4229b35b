# features: stereo feature extraction (thesis 6.1-6.4), visual robot detector (5.3.1), the
# evaluation of 7.2. ROS-free library coop_features; node stereo_features.
coop_library(coop_features
  SOURCES
    src/features/types.cpp
    src/features/segmentation.cpp
    src/features/detection.cpp
    src/features/classification.cpp
    src/features/sojka.cpp
    src/features/meanshift.cpp
    src/features/extractor.cpp
    src/features/robot_detector.cpp
    src/features/synthetic_scene.cpp
  LIBS ${OpenCV_LIBS})

coop_gtest(test_features_pipeline
  SOURCES test/unit/test_features_pipeline.cpp
  LIBS coop_features)

coop_gtest(test_features_segmentation
  SOURCES test/unit/test_features_segmentation.cpp
  LIBS coop_features)

coop_gtest(test_features_sojka
  SOURCES test/unit/test_features_sojka.cpp
  LIBS coop_features)

coop_gtest(test_features_robot_detector
  SOURCES test/unit/test_features_robot_detector.cpp
  LIBS coop_features coop_common
  DEFINITIONS COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# ROS glue and the stereo_features node.
coop_library(coop_features_ros ROS
  SOURCES src/ros/features_conversions.cpp src/ros/features_stereo_node.cpp
  LIBS coop_features coop_common)

coop_node(stereo_features
  SOURCES src/nodes/stereo_features_node.cpp
  LIBS coop_features_ros)

coop_gtest(test_features_conversions
  SOURCES test/unit/test_features_conversions.cpp
  LIBS coop_features_ros)

coop_rostest_gtest(test_features_stereo_node
  TEST test/integration/features_stereo.test
  SOURCES test/integration/features_stereo_test.cpp
  LIBS coop_features coop_sim)

# Evaluation set (thesis 7.2) on the simulated stereo pair of coop_sim.
coop_library(coop_features_eval
  SOURCES src/features/evaluation.cpp
  LIBS coop_features coop_sim)

coop_node(features_eval
  SOURCES src/features/features_eval_main.cpp
  LIBS coop_features_eval)

# The DOOR_CORNER landmark on the simulator's renders (recessed leaf, several view angles).
coop_gtest(test_features_door_corner
  SOURCES test/unit/test_features_door_corner.cpp
  LIBS coop_features_eval)

coop_bench(features
  SOURCES bench/bench_features.cpp
  LIBS coop_features_eval)
