<!-- Replays a recorded session with simulated time from the bag (rosbag play - -clock), in
     place of the simulated drivers: start the perception nodes next to it. Ends (and shuts
     the launch down) when the bag is played, unless loop:=true. -->
<launch>
  <arg name="bag" doc="bag file written by record.launch"/>
  <arg name="rate" default="1.0" doc="playback speed factor"/>
  <arg name="delay" default="1.0" doc="wall seconds to wait for subscribers before playing"/>
  <arg name="prefix" default="" doc="prefix for all replayed topics (e.g. /replay), '' = none"/>
  <arg name="loop" default="false"/>
  <arg name="clock" default="true" doc="publish /clock from the bag (false: another clock runs, e.g. a live sim_clock)"/>
  <arg name="clock_opt" value="$(eval '--clock' if arg('clock') else '')"/>
  <arg name="prefix_opt" value="$(eval '--prefix=' + arg('prefix') if arg('prefix') else '')"/>
  <arg name="loop_opt" value="$(eval '--loop' if arg('loop') else '')"/>
  <arg name="required" value="$(eval not arg('loop'))"/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="rosbag" type="play" name="sim_replay" output="log" required="$(arg required)"
        args="$(arg clock_opt) -r $(arg rate) -d $(arg delay) $(arg prefix_opt) $(arg loop_opt) $(arg bag)"/>
</launch>
