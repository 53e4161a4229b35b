<!-- The simulated RoSi II of one slave (in namespace ns). Needs that slave's odete_sim
     (its ground_truth/pose gives the robot pose); start it with
     odete_sim.launch skip_joints:="[rosi_rotation_joint]" (the default for slaves) so the
     rotation tf comes from here. -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the node into (e.g. /coop_nodelets); '' = its own process"/>
  <arg name="ns" default="slave1"/>
  <arg name="world" default="corridor_30x10"/>
  <arg name="other_robots" default="[]"/>
  <arg name="seed" default="1"/>
  <arg name="rotation_speed" default="0.5235987755982988"/>
  <param name="/use_sim_time" value="true"/>
  <group ns="$(arg ns)">
    <!-- the node's private parameters (as a process or as a nodelet) -->
    <group ns="rosi_sim">
      <rosparam command="load" file="$(find coop_mapping)/config/rosi_sim.yaml"/>
      <param name="world" value="$(arg world)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="rotation_speed" value="$(arg rotation_speed)"/>
      <param name="urdf" value="$(find coop_mapping)/config/urdf/odete2_slave.urdf"/>
      <param name="master_urdf" value="$(find coop_mapping)/config/urdf/odete2_master.urdf"/>
      <param name="slave_urdf" value="$(find coop_mapping)/config/urdf/odete2_slave.urdf"/>
      <rosparam param="other_robots" subst_value="true">$(arg other_robots)</rosparam>
    </group>
    <include file="$(find coop_mapping)/launch/coop_node.launch">
      <arg name="type" value="rosi_sim"/>
      <arg name="plugin" value="coop_mapping/RosiSim"/>
      <arg name="manager" value="$(arg manager)"/>
      <arg name="required" value="true"/>
    </include>
  </group>
</launch>
