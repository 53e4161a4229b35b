<!-- Records a simulated session to a bag: every robot's driver topics (scan, odom, cmd_vel,
     collision, ground_truth/pose, stereo images + camera_info, RoSi lines / camera /
     scan_finished), tf and tf_static; with results:=true also the scans and grids map_fusion
     fuses. Stop it with Ctrl-C (the bag is closed then).
     Replay with replay.launch. -->
<launch>
  <arg name="bag" default="$(optenv ROS_HOME /tmp)/sim_session.bag"/>
  <arg name="images" default="true" doc="false: leave the (large) camera images out"/>
  <arg name="driver_regex" value="/[^/]+/(scan|odom|cmd_vel|collision|ground_truth/pose|stereo/(left|right)/camera_info|rosi/(lines|camera/camera_info|scan_finished))"/>
  <arg name="image_regex" value="/[^/]+/(stereo/(left|right)/image_raw|rosi/camera/image_raw)"/>
  <arg name="results" default="false"
       doc="true: also the inputs of map_fusion (slaves' rosi/scan_done, masters' scan_results, grid, task_list), to replay the fusion"/>
  <arg name="results_regex" value="/[^/]+/(rosi/scan_done|scan_results|grid|task_list)"/>
  <arg name="regex" default="$(eval arg('driver_regex') + ('|' + arg('image_regex') if arg('images') else '') + ('|' + arg('results_regex') if arg('results') else ''))"/>
  <node pkg="rosbag" type="record" name="sim_record" output="log"
        args="-O $(arg bag) -e '$(arg regex)' /tf /tf_static"/>
</launch>
