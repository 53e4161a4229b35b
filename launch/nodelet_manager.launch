<!-- The nodelet manager the run's nodes load into (two_masters.launch / single_master.launch
     nodelets:=true, the nodelet rostests); nothing when manager is ''. Each coop_mapping nodelet
     spins its own queue on its own thread (src/ros/nodelets.cpp): the manager's pool only
     serves the load / unload requests. -->
<launch>
  <arg name="manager" doc="its name, e.g. /coop_nodelets; '' = no manager"/>
  <arg name="output" default="log"/>
  <node if="$(eval arg('manager') != '')" pkg="nodelet" type="nodelet" name="$(eval arg('manager').lstrip('/'))"
        args="manager" required="true" output="$(arg output)">
    <param name="num_worker_threads" value="1"/>
  </node>
</launch>
