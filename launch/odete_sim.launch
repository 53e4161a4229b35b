<!-- One simulated Odete2 (master or slave) in namespace ns: odete_sim driver + the robot's
     URDF as static tf. Start launch/sim_clock.launch once per run (or clock:=true here). -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the node into (e.g. /coop_nodelets); '' = its own process"/>
  <arg name="ns" default="master1"/>
  <arg name="type" default="$(eval 'master' if arg('ns').startswith('master') else 'slave')"/>
  <arg name="world" default="corridor_30x10"/>
  <arg name="other_robots" default="[]" doc="YAML list of the other robots' names"/>
  <arg name="publish_map_to_odom" default="false"/>
  <arg name="seed" default="1"/>
  <arg name="stereo" default="true" doc="render the stereo pair (masters)"/>
  <arg name="clock" default="false" doc="also start sim_clock"/>
  <arg name="real_time_factor" default="20.0"/>
  <arg name="skip_joints" default="$(eval '[rosi_rotation_joint]' if arg('type') == 'slave' else '[]')"
       doc="URDF joints another node publishes (slaves: the RoSi rotation, from rosi_sim)"/>

  <include if="$(arg clock)" file="$(find coop_mapping)/launch/sim_clock.launch">
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
  </include>
  <param name="/use_sim_time" value="true"/>

  <include file="$(find coop_mapping)/launch/robot_description.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="type" value="$(arg type)"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="skip_joints" value="$(arg skip_joints)"/>
  </include>
  <group ns="$(arg ns)">
    <!-- the node's private parameters (as a process or as a nodelet) -->
    <group ns="odete_sim">
      <rosparam command="load" file="$(find coop_mapping)/config/odete_sim.yaml"/>
      <param name="world" value="$(arg world)"/>
      <param name="robot_type" value="$(arg type)"/>
      <param name="publish_map_to_odom" value="$(arg publish_map_to_odom)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="stereo_enabled" value="$(arg stereo)"/>
      <param name="urdf" value="$(find coop_mapping)/config/urdf/odete2_$(arg type).urdf"/>
      <param name="master_urdf" value="$(find coop_mapping)/config/urdf/odete2_master.urdf"/>
      <param name="slave_urdf" value="$(find coop_mapping)/config/urdf/odete2_slave.urdf"/>
      <rosparam param="other_robots" subst_value="true">$(arg other_robots)</rosparam>
    </group>
    <include file="$(find coop_mapping)/launch/coop_node.launch">
      <arg name="type" value="odete_sim"/>
      <arg name="plugin" value="coop_mapping/OdeteSim"/>
      <arg name="manager" value="$(arg manager)"/>
      <arg name="required" value="true"/>
    </include>
  </group>
</launch>
