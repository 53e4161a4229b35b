<!-- One responder (thesis 5.2.2) for a master team: node /<team>/coordinator.
     roslaunch coop_mapping coordinator.launch team:=team1 robots:="[master1, slave1, slave2]" peer_ns:=/team2 -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the node into (e.g. /coop_nodelets); '' = its own process"/>
  <arg name="team" default="team1"/>
  <arg name="robots" default="[master1, slave1, slave2]"/>
  <arg name="peer_ns" default=""/>
  <arg name="peer_robots" default="[]"/>
  <arg name="down_timeout" default="3.0"/>
  <arg name="verify_period" default="0.5"/>
  <arg name="message_ttl" default="30.0"/>
  <arg name="output" default="screen"/>
  <group ns="$(arg team)">
    <!-- the node's private parameters (as a process or as a nodelet) -->
    <group ns="coordinator">
      <rosparam command="load" file="$(find coop_mapping)/config/coordinator.yaml"/>
      <rosparam param="robots" subst_value="true">$(arg robots)</rosparam>
      <rosparam param="peer_robots" subst_value="true">$(arg peer_robots)</rosparam>
      <param name="team" value="$(arg team)"/>
      <param name="peer_ns" value="$(arg peer_ns)"/>
      <param name="down_timeout" value="$(arg down_timeout)"/>
      <param name="verify_period" value="$(arg verify_period)"/>
      <param name="message_ttl" value="$(arg message_ttl)"/>
    </group>
    <include file="$(find coop_mapping)/launch/coop_node.launch">
      <arg name="type" value="coordinator"/>
      <arg name="plugin" value="coop_mapping/Coordinator"/>
      <arg name="manager" value="$(arg manager)"/>
      <arg name="required" value="true"/>
      <arg name="output" value="$(arg output)"/>
    </include>
  </group>
</launch>
