<!-- slave_agent of one slave (thesis 4.3.3, 5.5) in namespace ns.
     roslaunch coop_mapping slave_agent.launch ns:=slave1 team:="[slave1, slave2, slave3]" -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the node into (e.g. /coop_nodelets); '' = its own process"/>
  <arg name="ns" default="slave1"/>
  <arg name="master" default="master1"/>
  <arg name="team" default="[slave1, slave2]" doc="the master's slaves in priority order"/>
  <arg name="coordinator_ns" default="/team1"/>
  <arg name="distributed_variant" default="distributed"/>
  <arg name="initial_pose" default="[0.0, 0.0, 0.0]" doc="odom origin in map (odometry fallback)"/>
  <arg name="output" default="log"/>
  <group ns="$(arg ns)">
    <!-- the node's private parameters (as a process or as a nodelet) -->
    <group ns="slave_agent">
      <rosparam command="load" file="$(find coop_mapping)/config/slave_agent.yaml"/>
      <param name="master" value="$(arg master)"/>
      <param name="coordinator_ns" value="$(arg coordinator_ns)"/>
      <param name="distributed_variant" value="$(arg distributed_variant)"/>
      <rosparam param="team" subst_value="true">$(arg team)</rosparam>
      <rosparam param="initial_pose" subst_value="true">$(arg initial_pose)</rosparam>
    </group>
    <include file="$(find coop_mapping)/launch/coop_node.launch">
      <arg name="type" value="slave_agent"/>
      <arg name="plugin" value="coop_mapping/SlaveAgent"/>
      <arg name="manager" value="$(arg manager)"/>
      <arg name="output" value="$(arg output)"/>
    </include>
  </group>
</launch>
