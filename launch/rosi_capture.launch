<!-- RoSi range capture of one slave (thesis 6.5, 5.3.2). Include inside <group ns="slaveN">
     or pass ns:=slaveN. Needs the scanner driver (rosi_sim) in the same namespace. -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the node into (e.g. /coop_nodelets); '' = its own process"/>
  <arg name="ns" default="" doc="slave namespace ('' = the enclosing group's)"/>
  <arg name="ply_dir" default="" doc="write each scan's mesh as PLY here"/>
  <arg name="output" default="log"/>
  <group ns="$(arg ns)">
    <!-- the node's private parameters (as a process or as a nodelet) -->
    <group ns="rosi_capture">
      <rosparam command="load" file="$(find coop_mapping)/config/rosi_capture.yaml"/>
      <param name="urdf_file" value="$(find coop_mapping)/config/urdf/odete2_slave.urdf"/>
      <param name="master_urdf_file" value="$(find coop_mapping)/config/urdf/odete2_master.urdf"/>
      <param name="ply_dir" value="$(arg ply_dir)"/>
    </group>
    <include file="$(find coop_mapping)/launch/coop_node.launch">
      <arg name="type" value="rosi_capture"/>
      <arg name="plugin" value="coop_mapping/RosiCapture"/>
      <arg name="manager" value="$(arg manager)"/>
      <arg name="output" value="$(arg output)"/>
    </include>
  </group>
</launch>
