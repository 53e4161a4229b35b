<launch>
  <arg name="manager" default="" doc="nodelet manager to load the node into (e.g. /coop_nodelets); '' = its own process"/>
  <!-- EKF-SLAM (or localization against a feature map) for one robot:
       roslaunch coop_mapping ekf_slam.launch ns:=master1
       roslaunch coop_mapping ekf_slam.launch ns:=slave1 mode:=localization map_topic:=/master1/feature_map -->
  <arg name="ns" default="master1"/>
  <arg name="mode" default="slam"/>
  <arg name="type" default="$(eval 'slave' if arg('ns').startswith('slave') else 'master')"/>
  <arg name="urdf" default="$(find coop_mapping)/config/urdf/odete2_$(arg type).urdf"/>
  <arg name="start_pose" default="[0.0, 0.0, 0.0]"/>
  <arg name="map_file" default=""/>
  <arg name="map_topic" default=""/>
  <arg name="sensor_frame" default="$(arg ns)/stereo_left_optical"/>
  <arg name="output_dir" default="."/>
  <arg name="config" default="$(find coop_mapping)/config/ekf_slam.yaml"/>
  <arg name="output" default="screen"/>
  <group ns="$(arg ns)">
    <!-- the node's private parameters (as a process or as a nodelet) -->
    <group ns="ekf_slam">
      <rosparam command="load" file="$(arg config)"/>
      <param name="mode" value="$(arg mode)"/>
      <param name="urdf" value="$(arg urdf)"/>
      <rosparam param="start_pose" subst_value="true">$(arg start_pose)</rosparam>
      <param name="map_file" value="$(arg map_file)"/>
      <param name="map_topic" value="$(arg map_topic)"/>
      <param name="sensor_frame" value="$(arg sensor_frame)"/>
      <param name="output_dir" value="$(arg output_dir)"/>
    </group>
    <include file="$(find coop_mapping)/launch/coop_node.launch">
      <arg name="type" value="ekf_slam"/>
      <arg name="plugin" value="coop_mapping/EkfSlam"/>
      <arg name="manager" value="$(arg manager)"/>
      <arg name="output" value="$(arg output)"/>
    </include>
  </group>
</launch>
