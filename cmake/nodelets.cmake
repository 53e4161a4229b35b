# Nodelets (issue 10, speed): every C++ node of a run as a plugin of one nodelet manager
# (launch/*.launch manager:=/coop_nodelets; two_masters.launch / single_master.launch
# nodelets:=true). The executables stay: each node class is built once, in its domain's library,
# and both the node's main() and src/ros/nodelets.cpp construct it. nodelet_plugins.xml names
# the classes; package.xml exports it.
# nodelet and pluginlib come with find_package(catkin COMPONENTS ...) (CMakeLists.txt).
coop_library(coop_nodelets ROS
  SOURCES src/ros/nodelets.cpp
  LIBS coop_sim_ros coop_ros_common coop_ros_coordinator coop_ros_master_explorer
       coop_ros_slave_agent coop_ros_rosi coop_fusion_ros coop_ros_slam coop_features_ros)
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# The node and scenario rostests again with the nodes as nodelets (the same .test files, the
# same test nodes and checks, other roslaunch args): make demo's setting on lab_20x20, the
# stereo features with the driver's stereo rendering, and the EKF (the two nodelets the
# perception-off scenarios do not load).
coop_rostest(test/integration/scenario_lab.test
  ARGS nodelets:=true clock_step:=0.1 real_time_factor:=40 lock_step_drivers:=true
  DEPENDENCIES ${COOP_SCENARIO_NODES} coop_nodelets)
coop_rostest(test/integration/features_stereo.test ARGS manager:=/coop_nodelets
  DEPENDENCIES test_features_stereo_node odete_sim sim_clock coop_nodelets)
coop_rostest(test/integration/slam_loop.test ARGS manager:=/coop_nodelets
  DEPENDENCIES test_slam_loop coop_nodelets)
