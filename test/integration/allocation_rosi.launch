<!-- RoSi of one slave for the slave_agent tests: rosi_sim (driver) + rosi_capture
     (rosi/scan service, rosi/scan_done). -->
<launch>
  <arg name="ns"/>
  <arg name="world"/>
  <arg name="others" default="[]"/>
  <include file="$(find coop_mapping)/launch/rosi_sim.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg others)"/>
  </include>
  <include file="$(find coop_mapping)/launch/rosi_capture.launch">
    <arg name="ns" value="$(arg ns)"/>
  </include>
</launch>
