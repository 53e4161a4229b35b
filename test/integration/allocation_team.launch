<!-- Test rig for slave_agent (included by the slave_agent_*.test files): sim clock, the team's
     coordinator, three simulated slaves in lab_20x20 (odete_sim with the true map -> odom,
     RoSi driver and capture) and their slave_agents. The test node plays master1. -->
<launch>
  <arg name="world" default="lab_20x20"/>
  <!-- 5x: fast enough (a run is ~60-100 s of sim time), slow enough that the slaves' 10 Hz
       control and the coordinator keep up on a loaded 2-core machine -->
  <arg name="real_time_factor" default="5.0"/>
  <arg name="rosi" default="true" doc="start rosi_sim + rosi_capture on every slave"/>
  <arg name="team" value="[slave1, slave2, slave3]"/>

  <include file="$(find coop_mapping)/launch/sim_clock.launch">
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
  </include>
  <include file="$(find coop_mapping)/launch/coordinator.launch">
    <arg name="team" value="team1"/>
    <arg name="robots" value="[master1, slave1, slave2, slave3]"/>
    <arg name="down_timeout" value="3.0"/>
    <arg name="output" value="log"/>
  </include>

  <!-- slaveK: world start pose (the map frame is master1's start, world (2, 2)). -->
  <arg name="s1" value="[3.5, 2.0, 0.0]"/>
  <arg name="s2" value="[3.5, 3.5, 0.0]"/>
  <arg name="s3" value="[2.0, 5.0, 0.0]"/>
  <include file="$(find coop_mapping)/test/integration/allocation_slave.launch">
    <arg name="ns" value="slave1"/> <arg name="start" value="$(arg s1)"/>
    <arg name="others" value="[slave2, slave3]"/> <arg name="team" value="$(arg team)"/>
    <arg name="world" value="$(arg world)"/> <arg name="rosi" value="$(arg rosi)"/>
  </include>
  <include file="$(find coop_mapping)/test/integration/allocation_slave.launch">
    <arg name="ns" value="slave2"/> <arg name="start" value="$(arg s2)"/>
    <arg name="others" value="[slave1, slave3]"/> <arg name="team" value="$(arg team)"/>
    <arg name="world" value="$(arg world)"/> <arg name="rosi" value="$(arg rosi)"/>
  </include>
  <include file="$(find coop_mapping)/test/integration/allocation_slave.launch">
    <arg name="ns" value="slave3"/> <arg name="start" value="$(arg s3)"/>
    <arg name="others" value="[slave1, slave2]"/> <arg name="team" value="$(arg team)"/>
    <arg name="world" value="$(arg world)"/> <arg name="rosi" value="$(arg rosi)"/>
  </include>
</launch>
