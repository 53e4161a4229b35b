<!-- The single simulated time source: /clock at real_time_factor x wall time. Every node
     of a simulated run must see /use_sim_time = true (set here). -->
<launch>
  <arg name="real_time_factor" default="20.0"/>
  <arg name="step" default="0.01"/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="coop_mapping" type="sim_clock" name="sim_clock" required="true">
    <rosparam command="load" file="$(find coop_mapping)/config/sim_clock.yaml"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="step" value="$(arg step)"/>
  </node>
</launch>
