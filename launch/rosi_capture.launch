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
    <node unless="$(eval arg('manager') != '')" pkg="coop_mapping" type="rosi_capture" name="rosi_capture" output="$(arg output)"/>
    <node if="$(eval arg('manager') != '')" pkg="nodelet" type="nodelet" name="rosi_capture" output="$(arg output)"
          args="load coop_mapping/RosiCapture $(arg manager) --no-bond">
      <!-- the loader only waits: keep it off /clock (the manager's nodelets get the time) -->
      <remap from="/clock" to="/nodelet_loader/clock"/>
    </node>
  </group>
</launch>
