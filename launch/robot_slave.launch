<!-- One slave robot (thesis 3.3.3): simulated Odete2 with laser + RoSi, its description,
     RoSi capture, the EKF in localization-only mode (thesis 3.5.2: the slave matches its RoSi
     features with the master's feature map) and the slave agent. Include once per slave. -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the robot's nodes into (two_masters.launch nodelets:=true); '' = one process per node"/>
  <arg name="ns" default="slave1"/>
  <arg name="world" default="computer_center_60x20"/>
  <arg name="master" default="master1"/>
  <arg name="coordinator_ns" default="/team1"/>
  <arg name="team" default="[slave1]" doc="the master's slaves in priority order"/>
  <arg name="other_robots" default="[]"/>
  <arg name="slave_strategy" default="distributed" doc="distributed | distributed_v1 | centralized"/>
  <arg name="wheel_sigma" default="0.02" doc="odometry noise (eq. A.8) of the driver"/>
  <arg name="goal_search" default="1.5" doc="m around a task place searched for a reachable scan place"/>
  <arg name="scan_timeout_margin" default="30.0" doc="sim s rosi_capture waits beyond a scan's duration for its lines"/>
  <arg name="localization" default="$(eval float(arg('wheel_sigma')) &gt; 0.0)"
       doc="ekf_slam in localization mode on odometry + RoSi features against the master's
            feature map (forwarded by slave_agent), started at the known start pose
            (odete_sim's initialpose); false: odete_sim's true static map -> odom + odometry.
            Default: on with noisy odometry (wheel_sigma > 0, as two_masters.launch sets it with
            perception on); with exact odometry (perception off) there is nothing to correct and
            the masters send no landmarks"/>
  <arg name="face_task_heading" default="false" doc="turn to the task's heading before a scan (the masters' view planning; two_masters.launch view_planning)"/>
  <arg name="seed" default="1"/>
  <arg name="output" default="log"/>

  <include file="$(find coop_mapping)/launch/odete_sim.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="type" value="slave"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg other_robots)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="stereo" value="false"/>
    <arg name="publish_map_to_odom" value="$(eval not arg('localization'))"/>
  </include>
  <param name="$(arg ns)/odete_sim/wheel_sigma" value="$(arg wheel_sigma)"/>
  <param name="$(arg ns)/odete_sim/publish_initial_pose" value="$(arg localization)"/>
  <group if="$(arg localization)">
    <!-- the EKF's landmark frames are the RoSi features of each scan -->
    <remap from="landmarks" to="rosi/features"/>
    <include file="$(find coop_mapping)/launch/ekf_slam.launch">
    <arg name="manager" value="$(arg manager)"/>
      <arg name="ns" value="$(arg ns)"/>
      <arg name="mode" value="localization"/>
      <arg name="map_topic" value="master_feature_map"/>
      <arg name="sensor_frame" value="$(arg ns)/rosi"/>
      <arg name="output" value="$(arg output)"/>
    </include>
    <group ns="$(arg ns)/ekf_slam">
      <param name="initial_pose_topic" value="initialpose"/>
      <!-- the filter's wheel noise = the driver's (eq. A.8) -->
      <param name="sigma_v" value="$(arg wheel_sigma)"/>
      <!-- RoSi features are stamped at the scan start and published at its end (6 s + the
           lines' lag): keep odometry that long so they are fused at the scanning pose -->
      <param name="obs_max_delay" value="12.0"/>
    </group>
  </group>
  <include file="$(find coop_mapping)/launch/rosi_sim.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg other_robots)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>
  <include file="$(find coop_mapping)/launch/rosi_capture.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="$(arg ns)"/>
  </include>
  <include file="$(find coop_mapping)/launch/slave_agent.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="master" value="$(arg master)"/>
    <arg name="team" value="$(arg team)"/>
    <arg name="coordinator_ns" value="$(arg coordinator_ns)"/>
    <arg name="distributed_variant" value="$(eval 'distributed' if arg('slave_strategy') == 'centralized' else arg('slave_strategy'))"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <!-- A task place is where a master stood for its sweep: the master's own body is unknown or
       occupied in the grids, and with the inflation (robot_radius 0.65) no cell within
       0.40 + 0.65 m of the place is traversable. Search 1.5 m around it for the scan place. -->
  <param name="$(arg ns)/slave_agent/goal_search" value="$(arg goal_search)"/>
  <param name="$(arg ns)/slave_agent/face_task_heading" value="$(arg face_task_heading)"/>
  <!-- The sim clock runs on while a starved rosi_sim computes its lines: on a loaded machine the
       last lines of a 6 s scan arrived after the default 2 s margin and the scan was refused
       as partial. Wait longer (sim s) for them. -->
  <param name="$(arg ns)/rosi_capture/timeout_margin" value="$(arg scan_timeout_margin)"/>
</launch>
