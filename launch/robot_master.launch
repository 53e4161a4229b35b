<!-- One master robot (thesis 3.3.3): simulated Odete2 with laser + stereo, its description,
     stereo feature extraction, EKF-SLAM and the explorer. Include once per master.
     roslaunch coop_mapping robot_master.launch ns:=master1 world:=lab_20x20 (needs sim_clock
     and the team's coordinator: see two_masters.launch / single_master.launch). -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the robot's nodes into (two_masters.launch nodelets:=true); '' = one process per node"/>
  <arg name="ns" default="master1"/>
  <arg name="world" default="computer_center_60x20"/>
  <arg name="coordinator_ns" default="/team1"/>
  <arg name="peers" default="[]" doc="the other master(s)"/>
  <arg name="slaves" default="[]" doc="this master's slaves"/>
  <arg name="peer_slaves" default="{}" doc="the other masters' slaves, taken over on failure"/>
  <arg name="other_robots" default="[]" doc="every other robot of the run (sensing, collisions)"/>
  <arg name="master_strategy" default="dynamic"/>
  <arg name="slave_strategy" default="distributed"/>
  <arg name="perception" default="true" doc="stereo features + EKF-SLAM (false: true map->odom)"/>
  <arg name="wheel_sigma" default="0.02" doc="odometry noise (eq. A.8) of the driver = the EKF's sigma_v"/>
  <arg name="view_planning" default="false" doc="scan places planned for wall coverage while exploring (issue 19); false: a task where the master stops"/>
  <arg name="grid_size" default="0" doc="m, side of the explorer's fixed grid (centred on the map origin); 0: starts at 40 m and grows with the map"/>
  <arg name="seed" default="1"/>
  <arg name="output" default="log"/>

  <include file="$(find coop_mapping)/launch/odete_sim.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="type" value="master"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg other_robots)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="stereo" value="$(arg perception)"/>
    <arg name="publish_map_to_odom" value="$(eval not arg('perception'))"/>
  </include>

  <param name="$(arg ns)/odete_sim/wheel_sigma" value="$(arg wheel_sigma)"/>
  <group if="$(arg perception)">
    <include file="$(find coop_mapping)/launch/stereo_features.launch">
    <arg name="manager" value="$(arg manager)"/>
      <arg name="ns" value="$(arg ns)"/>
    </include>
    <include file="$(find coop_mapping)/launch/ekf_slam.launch">
    <arg name="manager" value="$(arg manager)"/>
      <arg name="ns" value="$(arg ns)"/>
    </include>
    <param name="$(arg ns)/ekf_slam/sigma_v" value="$(arg wheel_sigma)"/>
    <!-- Stereo landmark frames reach the filter 2-7 sim s after their images under a loaded
         simulation (render, transport and extraction at 5-10x real time); fused at the
         current estimate instead of their own time they turned a master's heading while it
         turned (a perception-on lab run mapped walls 45 degrees off). Keep 10 s of odometry
         so they are fused at the pose they were taken from. -->
    <param name="$(arg ns)/ekf_slam/obs_max_delay" value="10.0"/>
    <!-- Bearing noise floor 0.02 rad: a turning master's stereo frame shows the pose of
         odete_sim's last integration step, up to 0.2 s before its stamp when the simulation
         lags (bearing errors 0.005-0.02 rad against the 0.005 rad stereo_features claims);
         without it a 12 m door seen after a turn locked a heading error of 5-9 degrees in
         (lab_20x20 runs, doc/slam.md). -->
    <param name="$(arg ns)/ekf_slam/min_sigma_bearing" value="0.02"/>
    <!-- The EKF starts at the robot's known start pose in the map frame (master1's start),
         not at the origin: master2's feature map must be in the same frame as master1's
         (its slaves localize against it, map fusion merges both). -->
    <param name="$(arg ns)/odete_sim/publish_initial_pose" value="true"/>
    <param name="$(arg ns)/ekf_slam/initial_pose_topic" value="initialpose"/>
  </group>

  <include file="$(find coop_mapping)/launch/master_explorer.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="coordinator_ns" value="$(arg coordinator_ns)"/>
    <arg name="peers" value="$(arg peers)"/>
    <arg name="slaves" value="$(arg slaves)"/>
    <arg name="strategy" value="$(arg master_strategy)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <group ns="$(arg ns)">
    <param name="master_explorer/size_x" value="$(eval 40.0 if float(arg('grid_size')) &lt;= 0 else float(arg('grid_size')))"/>
    <param name="master_explorer/size_y" value="$(eval 40.0 if float(arg('grid_size')) &lt;= 0 else float(arg('grid_size')))"/>
    <param name="master_explorer/grow" value="$(eval float(arg('grid_size')) &lt;= 0)"/>
    <param name="master_explorer/view_planning" value="$(arg view_planning)"/>
    <rosparam param="master_explorer/peer_slaves" subst_value="true">$(arg peer_slaves)</rosparam>
    <param name="master_explorer/slave_strategy" value="$(arg slave_strategy)"/>
  </group>
</launch>
