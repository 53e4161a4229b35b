<!-- One simulated slave for the slave_agent tests: URDF tf, odete_sim (true map -> odom),
     optionally rosi_sim + rosi_capture, and slave_agent. -->
<launch>
  <arg name="ns"/>
  <arg name="start"/>
  <arg name="others"/>
  <arg name="team"/>
  <arg name="world"/>
  <arg name="rosi" default="true"/>
  <include file="$(find coop_mapping)/launch/robot_description.launch">
    <arg name="type" value="slave"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="skip_joints" value="$(eval '[rosi_rotation_joint]' if arg('rosi') else '[]')"/>
  </include>
  <group ns="$(arg ns)">
    <node pkg="coop_mapping" type="odete_sim" name="odete_sim">
      <rosparam command="load" file="$(find coop_mapping)/config/odete_sim.yaml"/>
      <param name="world" value="$(arg world)"/>
      <param name="robot_type" value="slave"/>
      <param name="publish_map_to_odom" value="true"/>
      <param name="urdf" value="$(find coop_mapping)/config/urdf/odete2_slave.urdf"/>
      <param name="master_urdf" value="$(find coop_mapping)/config/urdf/odete2_master.urdf"/>
      <param name="slave_urdf" value="$(find coop_mapping)/config/urdf/odete2_slave.urdf"/>
      <param name="scan_resolution_deg" value="1.0"/>
      <rosparam param="start_pose" subst_value="true">$(arg start)</rosparam>
      <rosparam param="other_robots" subst_value="true">$(arg others)</rosparam>
      <!-- allocation and navigation are tested with exact odometry (the EKF localization
           against the master's feature map is tested on its own, slam_localization.test) -->
      <param name="wheel_sigma" value="0.0"/>
    </node>
  </group>
  <include if="$(arg rosi)" file="$(find coop_mapping)/test/integration/allocation_rosi.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="others" value="$(arg others)"/>
  </include>
  <include file="$(find coop_mapping)/launch/slave_agent.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="team" value="$(arg team)"/>
  </include>
</launch>
