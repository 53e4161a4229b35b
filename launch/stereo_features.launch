<!-- stereo_features for one master (thesis 6.4, 5.3.1): doors, extinguishers, door corners
     and slaves from the stereo pair in namespace ns. -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the node into (e.g. /coop_nodelets); '' = its own process"/>
  <arg name="ns" default="master1"/>
  <arg name="segmentation" default="region_growing" doc="region_growing | mean_shift"/>
  <group ns="$(arg ns)">
    <!-- the node's private parameters (as a process or as a nodelet) -->
    <group ns="stereo_features">
      <rosparam command="load" file="$(find coop_mapping)/config/stereo_features.yaml"/>
      <param name="segmentation" value="$(arg segmentation)"/>
      <param name="urdf_file" value="$(find coop_mapping)/config/urdf/odete2_master.urdf"/>
      <param name="slave_urdf_file" value="$(find coop_mapping)/config/urdf/odete2_slave.urdf"/>
    </group>
    <include file="$(find coop_mapping)/launch/coop_node.launch">
      <arg name="type" value="stereo_features"/>
      <arg name="plugin" value="coop_mapping/StereoFeatures"/>
      <arg name="manager" value="$(arg manager)"/>
      <arg name="output" value="screen"/>
    </include>
  </group>
</launch>
