<!-- map_fusion (thesis 6.5.4 / 7.3): fuses the masters' scan_results and grids into the global
     map. Global by default; set ns to run it inside a master's namespace. -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the node into (e.g. /coop_nodelets); '' = its own process"/>
  <arg name="ns" default="/"/>
  <arg name="out_dir" default="$(find coop_mapping)/out/fusion"/>
  <arg name="save_on_shutdown" default="false"/>
  <arg name="scan_topics" default="[/master1/scan_results, /master2/scan_results]"/>
  <arg name="grid_topics" default="[/master1/grid, /master2/grid]"/>
  <arg name="truth_map" default=""/>
  <arg name="wall_height" default="3.0"/>
  <arg name="required" default="false"/>
  <group ns="$(arg ns)">
    <!-- the node's private parameters (as a process or as a nodelet) -->
    <group ns="map_fusion">
      <rosparam command="load" file="$(find coop_mapping)/config/map_fusion.yaml"/>
      <param name="out_dir" value="$(arg out_dir)"/>
      <param name="save_on_shutdown" value="$(arg save_on_shutdown)"/>
      <rosparam param="scan_topics" subst_value="true">$(arg scan_topics)</rosparam>
      <rosparam param="grid_topics" subst_value="true">$(arg grid_topics)</rosparam>
      <param name="truth_map" value="$(arg truth_map)"/>
      <param name="wall_height" value="$(arg wall_height)"/>
    </group>
    <include file="$(find coop_mapping)/launch/coop_node.launch">
      <arg name="type" value="map_fusion"/>
      <arg name="plugin" value="coop_mapping/MapFusion"/>
      <arg name="manager" value="$(arg manager)"/>
      <arg name="required" value="$(arg required)"/>
      <arg name="output" value="screen"/>
    </include>
  </group>
</launch>
