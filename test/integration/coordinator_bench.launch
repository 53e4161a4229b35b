<!-- ROS measurement of the coordinator (scripts/bench_protocol.sh): responder, raw-topic relay
     and the bench clients, each in its own process. -->
<launch>
  <arg name="out" default="$(env PWD)/bench_protocol.json"/>
  <arg name="messages" default="20000"/>
  <include file="$(find coop_mapping)/launch/coordinator.launch">
    <arg name="team" value="team1"/>
    <arg name="robots" value="[master1, slave1]"/>
    <arg name="output" value="log"/>
  </include>
  <node pkg="coop_mapping" type="coordinator_bench" name="raw_relay" output="log">
    <param name="mode" value="relay"/>
  </node>
  <node pkg="coop_mapping" type="coordinator_bench" name="coordinator_bench" output="screen" required="true">
    <param name="out" value="$(arg out)"/>
    <param name="messages" value="$(arg messages)"/>
  </node>
</launch>
