<!-- stereo_features for one master (thesis 6.4, 5.3.1): doors, extinguishers, door corners
     and slaves from the stereo pair in namespace ns. -->
<launch>
  <arg name="ns" default="master1"/>
  <arg name="segmentation" default="region_growing" doc="region_growing | mean_shift"/>
  <group ns="$(arg ns)">
    <node pkg="coop_mapping" type="stereo_features" name="stereo_features" output="screen">
      <rosparam command="load" file="$(find coop_mapping)/config/stereo_features.yaml"/>
      <param name="segmentation" value="$(arg segmentation)"/>
      <param name="urdf_file" value="$(find coop_mapping)/config/urdf/odete2_master.urdf"/>
      <param name="slave_urdf_file" value="$(find coop_mapping)/config/urdf/odete2_slave.urdf"/>
    </node>
  </group>
</launch>
