<!-- master_explorer for one master robot in namespace ns (the drivers, sim clock and
     coordinator are started elsewhere, e.g. launch/odete_sim.launch, launch/coordinator.launch).
     roslaunch coop_mapping master_explorer.launch ns:=master1 peers:="[master2]" strategy:=subareas -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the node into (e.g. /coop_nodelets); '' = its own process"/>
  <arg name="ns" default="master1"/>
  <arg name="coordinator_ns" default="/team1"/>
  <arg name="use_coordinator" default="true"/>
  <arg name="peers" default="[]"/>
  <arg name="slaves" default="[]"/>
  <arg name="strategy" default="frontier"/>
  <arg name="selection" default="prospect"/>
  <arg name="area" default="[]"/>
  <arg name="localization" default="tf"/>
  <arg name="output" default="log"/>
  <arg name="required" default="false"/>
  <group ns="$(arg ns)">
    <!-- the node's private parameters (as a process or as a nodelet) -->
    <group ns="master_explorer">
      <rosparam command="load" file="$(find coop_mapping)/config/master_explorer.yaml"/>
      <param name="coordinator_ns" value="$(arg coordinator_ns)"/>
      <param name="use_coordinator" value="$(arg use_coordinator)"/>
      <rosparam param="peers" subst_value="true">$(arg peers)</rosparam>
      <rosparam param="slaves" subst_value="true">$(arg slaves)</rosparam>
      <param name="strategy" value="$(arg strategy)"/>
      <param name="selection" value="$(arg selection)"/>
      <rosparam param="area" subst_value="true">$(arg area)</rosparam>
      <param name="localization" value="$(arg localization)"/>
    </group>
    <include file="$(find coop_mapping)/launch/coop_node.launch">
      <arg name="type" value="master_explorer"/>
      <arg name="plugin" value="coop_mapping/MasterExplorer"/>
      <arg name="manager" value="$(arg manager)"/>
      <arg name="required" value="$(arg required)"/>
      <arg name="output" value="$(arg output)"/>
    </include>
  </group>
</launch>
