<!-- One slave robot (thesis 3.3.3): simulated Odete2 with laser + RoSi, its description,
     RoSi capture and the slave agent. Include once per slave. -->
<launch>
  <arg name="ns" default="slave1"/>
  <arg name="world" default="computer_center_60x20"/>
  <arg name="master" default="master1"/>
  <arg name="coordinator_ns" default="/team1"/>
  <arg name="team" default="[slave1]" doc="the master's slaves in priority order"/>
  <arg name="other_robots" default="[]"/>
  <arg name="slave_strategy" default="distributed" doc="distributed | distributed_v1 | centralized"/>
  <arg name="wheel_sigma" default="0.02" doc="odometry noise (eq. A.8) of the driver"/>
  <arg name="seed" default="1"/>
  <arg name="output" default="log"/>

  <include file="$(find coop_mapping)/launch/odete_sim.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="type" value="slave"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg other_robots)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="stereo" value="false"/>
    <arg name="publish_map_to_odom" value="true"/>
  </include>
  <param name="$(arg ns)/odete_sim/wheel_sigma" value="$(arg wheel_sigma)"/>
  <include file="$(find coop_mapping)/launch/rosi_sim.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg other_robots)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>
  <include file="$(find coop_mapping)/launch/rosi_capture.launch">
    <arg name="ns" value="$(arg ns)"/>
  </include>
  <include file="$(find coop_mapping)/launch/slave_agent.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="master" value="$(arg master)"/>
    <arg name="team" value="$(arg team)"/>
    <arg name="coordinator_ns" value="$(arg coordinator_ns)"/>
    <arg name="distributed_variant" value="$(eval 'distributed' if arg('slave_strategy') == 'centralized' else arg('slave_strategy'))"/>
    <arg name="output" value="$(arg output)"/>
  </include>
</launch>
