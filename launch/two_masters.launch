<!-- The two-master / n-slave scenario (thesis 3.2, 7.3): the sim clock, one responder per
     master team (the two linked), two masters, slaves_per_master slaves each (0..4; team1 has
     slave1..slaveK, team2 slaveK+1..slave2K), map fusion and the scenario monitor. The monitor
     is required: it ends the run when the masters are done and every task is scanned and fused,
     after writing out_dir (summary.json, maps, pictures).
       roslaunch coop_mapping two_masters.launch world:=lab_20x20 slaves_per_master:=1
     Any map_server-style world works: world:=path/to/world.yaml (with features: auto). -->
<launch>
  <arg name="world" default="computer_center_60x20" doc="built-in name or path/to/world.yaml"/>
  <arg name="slaves_per_master" default="2" doc="0..4"/>
  <arg name="master_strategy" default="dynamic" doc="frontier | subareas | dynamic"/>
  <arg name="slave_strategy" default="distributed" doc="centralized | distributed"/>
  <arg name="perception" default="true" doc="stereo features + EKF-SLAM on the masters"/>
  <arg name="slave_localization" default="$(arg perception)"
       doc="slaves localize with the EKF against their master's feature map (robot_slave.launch
            localization); without perception there is no feature map: true map -> odom"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_fps" default="30" doc="rviz frame rate (a headless render check uses less)"/>
  <arg name="record" default="false" doc="record the run to out_dir/run.bag"/>
  <arg name="seed" default="1"/>
  <arg name="out_dir" default="$(find coop_mapping)/out/demo"/>
  <arg name="real_time_factor" default="30.0" doc="with lock_step the maximum"/>
  <arg name="lock_step" default="true"
       doc="the clock holds while a robot's cmd_vel is more than 0.45 sim s late (sim_clock ~heartbeat_topics):
            a loaded machine slows the run down instead of the drivers stopping on stale commands"/>
  <arg name="lock_step_drivers" default="false"
       doc="with lock_step, the drivers' odom (every clock step) and the slaves' rosi/lines (during a
            RoSi scan) hold the clock too, at driver_max_lag: a starved odete_sim integrates at most
            0.2 s a step, so its robot fell behind its commands (its master saw 'stuck'), and a starved
            rosi_sim made a scan take 100 sim s (the slave gave it up after 60 s); make demo sets it"/>
  <arg name="driver_max_lag" default="0.25" doc="sim s; more than one clock step + the drivers' period (one step)"/>
  <arg name="clock_step" default="0.02"
       doc="sim s per /clock message: every node receives each one (0.02 = the 50 Hz odometry)"/>
  <arg name="timeout" default="3600" doc="sim seconds before the run is given up"/>
  <arg name="output" default="log"/>
  <arg name="monitor_required" default="true" doc="the run ends when the monitor exits (rostests: false)"/>
  <arg name="extra_clock_subscribers" default="0"
       doc="nodes of a rostest that also subscribe to /clock (test, kill node): the clock waits for them too, or it starts before the last robot is up"/>
  <arg name="wheel_sigma" default="$(eval 0.02 if arg('perception') else 0.0)"
       doc="odometry noise of every driver (eq. A.8) and the EKF's sigma_v; 0 without perception
            (nothing would correct the drift of the masters' maps)"/>
  <arg name="down_timeout" default="10.0"
       doc="wall s a robot may stay silent before its responder declares it down: the simulated
            robots share the machine's cores and a busy node answers VERIFY late"/>
  <arg name="message_ttl" default="60.0" doc="wall s a message to a down robot is kept"/>
  <arg name="nodelets" default="false"
       doc="every C++ node of the run (drivers, explorers, slaves, responders, fusion) as a nodelet of one
            manager process, /coop_nodelets (not with machines:=true): one /clock subscriber instead of
            ~30 and messages between nodes inside one process; make demo sets it (doc/scenario.md)"/>
  <arg name="view_planning" default="false"
       doc="the masters plan scan places for wall coverage while they explore (issue 19, doc/exploration.md); false: a task where a master stops for a sweep"/>
  <arg name="grid_size" default="0"
       doc="m, side of the masters' square grids centred on master1's start, fixed; 0 (default): the grids
            start at 40 m and grow with the map (master_explorer ~grow), no size needed for any world"/>

  <!-- Multi-machine (README "Running on several machines"): with machines:=true every robot's
       nodes run on its own host through <machine> tags (roslaunch starts them over SSH;
       a host whose address is this machine's runs locally). master1's host also runs the
       clock, team1's responder, map fusion and the monitor; master2's host team2's responder. -->
  <arg name="machines" default="false"/>
  <arg name="default_host" default="localhost"/>
  <arg name="master1_host" default="$(arg default_host)"/>
  <arg name="master2_host" default="$(arg default_host)"/>
  <arg name="slave1_host" default="$(arg default_host)"/>
  <arg name="slave2_host" default="$(arg default_host)"/>
  <arg name="slave3_host" default="$(arg default_host)"/>
  <arg name="slave4_host" default="$(arg default_host)"/>
  <arg name="slave5_host" default="$(arg default_host)"/>
  <arg name="slave6_host" default="$(arg default_host)"/>
  <arg name="slave7_host" default="$(arg default_host)"/>
  <arg name="slave8_host" default="$(arg default_host)"/>
  <arg name="ssh_user" default="" doc="user on the robots' hosts (empty: the current user)"/>
  <arg name="env_loader" default="$(find coop_mapping)/scripts/machine_env.sh"
       doc="run on each remote host before its nodes: sources ROS and this package's devel space"/>
  <arg name="machine_timeout" default="30.0" doc="s a remote host may take to start its roslaunch"/>

  <arg name="manager" value="$(eval '/coop_nodelets' if arg('nodelets') and not arg('machines') else '')"/>
  <arg name="slaves_total" value="$(eval 2 * int(arg('slaves_per_master')))"/>
  <arg name="team1_slaves" value="$(eval ['[]', '[slave1]', '[slave1, slave2]', '[slave1, slave2, slave3]', '[slave1, slave2, slave3, slave4]'][int(arg('slaves_per_master'))])"/>
  <arg name="team2_slaves" value="$(eval ['[]', '[slave2]', '[slave3, slave4]', '[slave4, slave5, slave6]', '[slave5, slave6, slave7, slave8]'][int(arg('slaves_per_master'))])"/>
  <arg name="all_robots" value="$(eval ['[master1, master2]', '[master1, master2, slave1, slave2]', '[master1, master2, slave1, slave2, slave3, slave4]', '[master1, master2, slave1, slave2, slave3, slave4, slave5, slave6]', '[master1, master2, slave1, slave2, slave3, slave4, slave5, slave6, slave7, slave8]'][int(arg('slaves_per_master'))])"/>

  <param name="/use_sim_time" value="true"/>
  <group if="$(arg machines)"><machine name="master1" address="$(arg master1_host)" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include file="$(find coop_mapping)/launch/sim_clock.launch">
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="step" value="$(arg clock_step)"/>
  </include>
  <!-- The clock stands at its start until every node of the run has subscribed to /clock
       (starting ~25 processes takes tens of wall seconds on a loaded machine): sim_clock
       itself, 2 responders, 3 nodes per master (+2 with perception), 5 per slave (+1 with slave_localization), map_fusion,
       the monitor, rosbag / rviz when on, and extra_clock_subscribers (a rostest's nodes: uncounted,
       they would make the clock start before the last robot is up). -->
  <arg name="run_nodes" value="$(eval 3 + 2 * (5 if arg('perception') else 3) + 2 * (6 if arg('slave_localization') else 5) * int(arg('slaves_per_master')) + 2)"/>
  <param name="/sim_clock/wait_for_subscribers"
         value="$(eval (int(arg('run_nodes')) if arg('manager') == '' else 3) + (1 if arg('record') else 0) + (1 if arg('rviz') else 0) + int(arg('extra_clock_subscribers')))"/>
  <!-- As nodelets: sim_clock, the monitor and the manager subscribe; the clock also waits until
       the manager has loaded the run's other nodes (all but sim_clock and the monitor). -->
  <group if="$(eval arg('manager') != '')">
    <param name="/sim_clock/wait_nodelet_manager" value="$(arg manager)"/>
    <param name="/sim_clock/wait_nodelets" value="$(eval int(arg('run_nodes')) - 2)"/>
    <include file="$(find coop_mapping)/launch/nodelet_manager.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="output" value="$(arg output)"/>
    </include>
  </group>
  <param name="/sim_clock/wait_timeout" value="300.0"/>
  <rosparam if="$(arg lock_step)" param="/sim_clock/heartbeat_topics" subst_value="true">$(eval '[' + ', '.join(['/' + r + '/cmd_vel' for r in arg('all_robots').strip('[]').split(', ')] + (list(map(lambda t, l: t + l, ['/' + r + '/odom:' for r in arg('all_robots').strip('[]').split(', ')] + ['/' + r + '/rosi/lines:' for r in arg('all_robots').strip('[]').split(', ') if r.startswith('slave')], [str(arg('driver_max_lag'))] * 20)) if arg('lock_step_drivers') else [])) + ']')</rosparam>

  <include file="$(find coop_mapping)/launch/coordinator.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="team" value="team1"/>
    <arg name="down_timeout" value="$(arg down_timeout)"/>
    <arg name="message_ttl" value="$(arg message_ttl)"/>
    <arg name="robots" value="$(eval ['[master1]', '[master1, slave1]', '[master1, slave1, slave2]', '[master1, slave1, slave2, slave3]', '[master1, slave1, slave2, slave3, slave4]'][int(arg('slaves_per_master'))])"/>
    <arg name="peer_ns" value="/team2"/>
    <arg name="peer_robots" value="$(eval ['[master2]', '[master2, slave2]', '[master2, slave3, slave4]', '[master2, slave4, slave5, slave6]', '[master2, slave5, slave6, slave7, slave8]'][int(arg('slaves_per_master'))])"/>
  </include>
  <group if="$(arg machines)"><machine name="master2" address="$(arg master2_host)" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include file="$(find coop_mapping)/launch/coordinator.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="team" value="team2"/>
    <arg name="down_timeout" value="$(arg down_timeout)"/>
    <arg name="message_ttl" value="$(arg message_ttl)"/>
    <arg name="robots" value="$(eval ['[master2]', '[master2, slave2]', '[master2, slave3, slave4]', '[master2, slave4, slave5, slave6]', '[master2, slave5, slave6, slave7, slave8]'][int(arg('slaves_per_master'))])"/>
    <arg name="peer_ns" value="/team1"/>
    <arg name="peer_robots" value="$(eval ['[master1]', '[master1, slave1]', '[master1, slave1, slave2]', '[master1, slave1, slave2, slave3]', '[master1, slave1, slave2, slave3, slave4]'][int(arg('slaves_per_master'))])"/>
  </include>

  <group if="$(arg machines)"><machine name="master1" address="$(arg master1_host)" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include file="$(find coop_mapping)/launch/robot_master.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="master1"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="coordinator_ns" value="/team1"/>
    <arg name="peers" value="[master2]"/>
    <arg name="slaves" value="$(arg team1_slaves)"/>
    <arg name="peer_slaves" value="$(eval '{master2: ' + arg('team2_slaves') + '}')"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="master_strategy" value="$(arg master_strategy)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="perception" value="$(arg perception)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="grid_size" value="$(arg grid_size)"/>
    <arg name="view_planning" value="$(arg view_planning)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 1)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <group if="$(arg machines)"><machine name="master2" address="$(arg master2_host)" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include file="$(find coop_mapping)/launch/robot_master.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="master2"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="coordinator_ns" value="/team2"/>
    <arg name="peers" value="[master1]"/>
    <arg name="slaves" value="$(arg team2_slaves)"/>
    <arg name="peer_slaves" value="$(eval '{master1: ' + arg('team1_slaves') + '}')"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="master_strategy" value="$(arg master_strategy)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="perception" value="$(arg perception)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="grid_size" value="$(arg grid_size)"/>
    <arg name="view_planning" value="$(arg view_planning)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 2)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <group if="$(arg machines)"><machine name="slave1" address="$(arg slave1_host)" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include if="$(eval int(arg('slaves_per_master')) &gt;= 1)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="slave1"/>
    <arg name="master" value="master1"/>
    <arg name="coordinator_ns" value="/team1"/>
    <arg name="team" value="$(arg team1_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 11)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <group if="$(arg machines)"><machine name="slave2" address="$(arg slave2_host)" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include if="$(eval int(arg('slaves_per_master')) &gt;= 2)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="slave2"/>
    <arg name="master" value="master1"/>
    <arg name="coordinator_ns" value="/team1"/>
    <arg name="team" value="$(arg team1_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 12)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <group if="$(arg machines)"><machine name="slave3" address="$(arg slave3_host)" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include if="$(eval int(arg('slaves_per_master')) &gt;= 3)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="slave3"/>
    <arg name="master" value="master1"/>
    <arg name="coordinator_ns" value="/team1"/>
    <arg name="team" value="$(arg team1_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 13)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <group if="$(arg machines)"><machine name="slave4" address="$(arg slave4_host)" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include if="$(eval int(arg('slaves_per_master')) &gt;= 4)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="slave4"/>
    <arg name="master" value="master1"/>
    <arg name="coordinator_ns" value="/team1"/>
    <arg name="team" value="$(arg team1_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 14)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <group if="$(arg machines)"><machine name="$(eval 'slave' + str(int(arg('slaves_per_master')) + 1))" address="$(eval arg('slave' + str(int(arg('slaves_per_master')) + 1) + '_host'))" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include if="$(eval int(arg('slaves_per_master')) &gt;= 1)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="$(eval 'slave' + str(int(arg('slaves_per_master')) + 1))"/>
    <arg name="master" value="master2"/>
    <arg name="coordinator_ns" value="/team2"/>
    <arg name="team" value="$(arg team2_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 21)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <group if="$(arg machines)"><machine name="$(eval 'slave' + str(int(arg('slaves_per_master')) + 2))" address="$(eval arg('slave' + str(int(arg('slaves_per_master')) + 2) + '_host'))" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include if="$(eval int(arg('slaves_per_master')) &gt;= 2)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="$(eval 'slave' + str(int(arg('slaves_per_master')) + 2))"/>
    <arg name="master" value="master2"/>
    <arg name="coordinator_ns" value="/team2"/>
    <arg name="team" value="$(arg team2_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 22)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <group if="$(arg machines)"><machine name="$(eval 'slave' + str(int(arg('slaves_per_master')) + 3))" address="$(eval arg('slave' + str(int(arg('slaves_per_master')) + 3) + '_host'))" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include if="$(eval int(arg('slaves_per_master')) &gt;= 3)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="$(eval 'slave' + str(int(arg('slaves_per_master')) + 3))"/>
    <arg name="master" value="master2"/>
    <arg name="coordinator_ns" value="/team2"/>
    <arg name="team" value="$(arg team2_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 23)"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <group if="$(arg machines)"><machine name="$(eval 'slave' + str(int(arg('slaves_per_master')) + 4))" address="$(eval arg('slave' + str(int(arg('slaves_per_master')) + 4) + '_host'))" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include if="$(eval int(arg('slaves_per_master')) &gt;= 4)" file="$(find coop_mapping)/launch/robot_slave.launch">
    <arg name="face_task_heading" value="$(arg view_planning)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="localization" value="$(arg slave_localization)"/>
    <arg name="ns" value="$(eval 'slave' + str(int(arg('slaves_per_master')) + 4))"/>
    <arg name="master" value="master2"/>
    <arg name="coordinator_ns" value="/team2"/>
    <arg name="team" value="$(arg team2_slaves)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="other_robots" value="$(arg all_robots)"/>
    <arg name="slave_strategy" value="$(arg slave_strategy)"/>
    <arg name="wheel_sigma" value="$(arg wheel_sigma)"/>
    <arg name="seed" value="$(eval int(arg('seed')) + 24)"/>
    <arg name="output" value="$(arg output)"/>
  </include>

  <group if="$(arg machines)"><machine name="master1" address="$(arg master1_host)" user="$(arg ssh_user)"
    env-loader="$(arg env_loader)" timeout="$(arg machine_timeout)" default="true"/></group>
  <include file="$(find coop_mapping)/launch/map_fusion.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="ns" value="fusion"/>
    <arg name="out_dir" value="$(arg out_dir)"/>
    <arg name="scan_topics" value="[/master1/scan_results, /master2/scan_results]"/>
    <arg name="grid_topics" value="[/master1/grid, /master2/grid]"/>
  </include>

  <node pkg="coop_mapping" type="scenario_monitor" name="scenario_monitor" output="screen" required="$(arg monitor_required)">
    <!-- a complete run ends the launch as Ctrl-C does (no "REQUIRED process has died") -->
    <param name="end_launch" value="$(arg monitor_required)"/>
    <param name="world" value="$(arg world)"/>
    <rosparam param="masters">[master1, master2]</rosparam>
    <rosparam param="slaves" subst_value="true">$(eval arg('all_robots').replace('master1, master2', '').replace('[, ', '[').replace('[]', '[]'))</rosparam>
    <rosparam param="coordinators">[/team1, /team2]</rosparam>
    <param name="out_dir" value="$(arg out_dir)"/>
    <param name="fusion_save_service" value="/fusion/save"/>
    <param name="master_strategy" value="$(arg master_strategy)"/>
    <param name="slave_strategy" value="$(arg slave_strategy)"/>
    <param name="timeout" value="$(arg timeout)"/>
  </node>

  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-a -x '(.*)/image_raw(.*)' -O $(arg out_dir)/run.bag"/>
  <!-- rviz with config/rviz/two_masters.rviz, its view framed on the world (scripts/rviz_scenario.py) -->
  <node if="$(arg rviz)" pkg="coop_mapping" type="rviz_scenario.py" name="rviz"
        args="--world $(arg world) --perception $(arg perception) --template $(find coop_mapping)/config/rviz/two_masters.rviz --out $(arg out_dir) --slaves $(arg slaves_total) --fps $(arg rviz_fps)"/>
</launch>
