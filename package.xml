<?xml version="1.0"?>
<package format="3">
  <name>coop_mapping</name>
  <version>0.1.0</version>
  <description>
    Cooperative 3D mapping of unknown indoor buildings by a team of master robots
    (planar laser + stereo camera: exploration, landmarks, EKF-SLAM) and slave robots
    (rotating laser scanner RoSi: 3D range images), after the master-slave framework of
    the thesis in shared/spec. Includes simulated Odete2/RoSi drivers, the responder
    protocol, task allocation and 3D map fusion.
  </description>
  <maintainer email="dev@coop-mapping.example.org">coop_mapping developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_depend>libgtest-dev</build_depend>
  <build_depend>benchmark</build_depend>
  <build_depend>nlohmann-json-dev</build_depend>
  <build_depend>cli11</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <!-- ros::package::getPath: the package's config/ (default URDFs, EKF parameters) -->
  <depend>roslib</depend>
  <depend>xmlrpcpp</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <!-- tf2/utils.h (tf2::getYaw of a message) includes tf2_geometry_msgs -->
  <depend>tf2_geometry_msgs</depend>
  <depend>message_filters</depend>
  <!-- sim_clock's heartbeat subscriptions of any type (topic_tools::ShapeShifter) -->
  <depend>topic_tools</depend>
  <depend>cv_bridge</depend>
  <depend>libopencv-dev</depend>
  <depend>libpcl-all-dev</depend>
  <depend>eigen</depend>
  <depend>octomap</depend>
  <depend>urdfdom</depend>
  <depend>yaml-cpp</depend>
  <!-- src/ros/nodelets.cpp; pluginlib finds nodelet_plugins.xml through the export below -->
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>

  <exec_depend>rviz</exec_depend>

  <test_depend>rostest</test_depend>
  <!-- the Python test nodes (test/integration/*.py) -->
  <test_depend>rospy</test_depend>
  <test_depend>rosnode</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>python3-rospkg</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
