<!-- One master and n slaves (0..4): the general approach of thesis 4.3.1 with slaves (4.3.3).
       roslaunch coop_mapping single_master.launch world:=corridor_30x10 slaves:=2 -->
<launch>
  <arg name="world" default="computer_center_60x20" doc="built-in name or path/to/world.yaml"/>
  <arg name="slaves" default="2" doc="0..4"/>
  <arg name="slave_strategy" default="distributed" doc="centralized | distributed"/>
  <arg name="perception" default="true"/>
  <arg name="slave_localization" default="$(arg perception)"
       doc="slaves localize with the EKF against the master's feature map (as two_masters.launch)"/>
  <arg name="rviz" default="false"/>
  <arg name="record" default="false"/>
  <arg name="seed" default="1"/>
  <arg name="out_dir" default="$(find coop_mapping)/out/single"/>
  <arg name="real_time_factor" default="30.0"/>
  <arg name="timeout" default="3600"/>
  <arg name="output" default="log"/>
  <arg name="monitor_required" default="true" doc="the run ends when the monitor exits (rostests: false)"/>
  <arg name="extra_clock_subscribers" default="0"
       doc="nodes of a rostest that also subscribe to /clock (test, kill node): the clock waits for them too, or it starts before the last robot is up"/>
  <arg name="clock_step" default="0.02" doc="sim s per /clock message"/>
  <arg name="wheel_sigma" default="$(eval 0.02 if arg('perception') else 0.0)"
       doc="odometry noise of every driver and the EKF's sigma_v; 0 without perception (as two_masters.launch)"/>
  <arg name="down_timeout" default="10.0" doc="wall s a robot may stay silent before it is declared down"/>
  <arg name="message_ttl" default="60.0" doc="wall s a message to a down robot is kept"/>
  <arg name="nodelets" default="false" doc="the run's C++ nodes as nodelets of /coop_nodelets (as two_masters.launch)"/>
  <arg name="manager" value="$(eval '/coop_nodelets' if arg('nodelets') else '')"/>
  <arg name="view_planning" default="false"
       doc="the masters plan scan places for wall coverage while they explore (issue 19, doc/exploration.md); false: a task where a master stops for a sweep"/>
  <arg name="grid_size" default="0"
       doc="m, side of the masters' square grids centred on master1's start, fixed; 0 (default): the grids
            start at 40 m and grow with the map (master_explorer ~grow), no size needed for any world"/>

  <arg name="team_slaves" value="$(eval ['[]', '[slave1]', '[slave1, slave2]', '[slave1, slave2, slave3]', '[slave1, slave2, slave3, slave4]'][int(arg('slaves'))])"/>
  <arg name="all_robots" value="$(eval ['[master1]', '[master1, slave1]', '[master1, slave1, slave2]', '[master1, slave1, slave2, slave3]', '[master1, slave1, slave2, slave3, slave4]'][int(arg('slaves'))])"/>

  <param name="/use_sim_time" value="true"/>
  <include file="$(find coop_mapping)/launch/sim_clock.launch">
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="step" value="$(arg clock_step)"/>
  </include>
  <!-- The clock waits for every node of the run (see two_masters.launch): sim_clock, the
       responder, 3 master nodes (+2 with perception), 5 per slave (+1 with slave_localization),
       map_fusion, the monitor. -->
  <arg name="run_nodes" value="$(eval 2 + (5 if arg('perception') else 3) + (6 if arg('slave_localization') else 5) * int(arg('slaves')) + 2)"/>
  <param name="/sim_clock/wait_for_subscribers"
         value="$(eval (int(arg('run_nodes')) if arg('manager') == '' else 3) + (1 if arg('record') else 0) + (1 if arg('rviz') else 0) + int(arg('extra_clock_subscribers')))"/>
  <!-- As nodelets (see two_masters.launch): the manager, and the clock waits for its nodelets. -->
  <group if="$(eval arg('manager') != '')">
    <param name="/sim_clock/wait_nodelet_manager" value="$(arg manager)"/>
    <param name="/sim_clock/wait_nodelets" value="$(eval int(arg('run_nodes')) - 2)"/>
    <include file="$(find coop_mapping)/launch/nodelet_manager.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="output" value="$(arg output)"/>
    </include>
  </group>
  <param name="/sim_clock/wait_timeout" value="300.0"/>
  <include file="$(find coop_mapping)/launch/coordinator.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="team" value="team1"/>
    <arg name="down_timeout" value="$(arg down_timeout)"/>
    <arg name="message_ttl" value="$(arg message_ttl)"/>
    <arg name="robots" value="$(eval ['[master1]', '[master1, slave1]', '[master1, slave1, slave2]', '[master1, slave1, slave2, slave3]', '[master1, slave1, slave2, slave3, slave4]'][int(arg('slaves'))])"/>
  </include>
  <include file="$(find coop_mapping)/launch/robot_master.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="master1"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="coordinator_ns" value="/team1"/>
    <arg name="slaves" value="$(arg team_slaves)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="master_strategy" value="frontier"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="perception" value="$(arg perception)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="grid_size" value="$(arg grid_size)"/>
    <arg name="view_planning" value="$(arg view_planning)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 1)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include if="$(eval int(arg('slaves')) &gt;= 1)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="slave1"/>
    <arg name="master" value="master1"/>
    <arg name="coordinator_ns" value="/team1"/>
    <arg name="team" value="$(arg team_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 11)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include if="$(eval int(arg('slaves')) &gt;= 2)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="slave2"/>
    <arg name="master" value="master1"/>
    <arg name="coordinator_ns" value="/team1"/>
    <arg name="team" value="$(arg team_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 12)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include if="$(eval int(arg('slaves')) &gt;= 3)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="slave3"/>
    <arg name="master" value="master1"/>
    <arg name="coordinator_ns" value="/team1"/>
    <arg name="team" value="$(arg team_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 13)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <include if="$(eval int(arg('slaves')) &gt;= 4)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="slave4"/>
    <arg name="master" value="master1"/>
    <arg name="coordinator_ns" value="/team1"/>
    <arg name="team" value="$(arg team_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 14)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <include file="$(find coop_mapping)/launch/map_fusion.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="fusion"/>
    <arg name="out_dir" value="$(arg out_dir)"/>
    <arg name="scan_topics" value="[/master1/scan_results]"/>
    <arg name="grid_topics" value="[/master1/grid]"/>
  </include>
  <node pkg="coop_mapping" type="scenario_monitor" name="scenario_monitor" output="screen" required="$(arg monitor_required)">
    <!-- a complete run ends the launch as Ctrl-C does (no "REQUIRED process has died") -->
    <param name="end_launch" value="$(arg monitor_required)"/>
    <param name="world" value="$(arg world)"/>
    <rosparam param="masters">[master1]</rosparam>
    <rosparam param="slaves" subst_value="true">$(arg team_slaves)</rosparam>
    <rosparam param="coordinators">[/team1]</rosparam>
    <param name="out_dir" value="$(arg out_dir)"/>
    <param name="fusion_save_service" value="/fusion/save"/>
    <param name="master_strategy" value="single"/>
    <param name="slave_strategy" value="$(arg slave_strategy)"/>
    <param name="timeout" value="$(arg timeout)"/>
  </node>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-a -x '(.*)/image_raw(.*)' -O $(arg out_dir)/run.bag"/>
  <!-- rviz with config/rviz/two_masters.rviz, its view framed on the world (scripts/rviz_scenario.py) -->
  <node if="$(arg rviz)" pkg="coop_mapping" type="rviz_scenario.py" name="rviz"
        args="--world $(arg world) --perception $(arg perception) --template $(find coop_mapping)/config/rviz/two_masters.rviz --out $(arg out_dir) --slaves $(arg slaves)"/>
</launch>
