<!-- One coop_mapping node, as its own process (manager '') or as a nodelet of `manager`
     (nodelet_plugins.xml). The node launch files include it inside the robot's namespace after
     setting the node's private parameters in <group ns="NAME">, so both forms read the same
     ones; remaps of the enclosing launch apply to both. -->
<launch>
  <arg name="type" doc="the executable in lib/coop_mapping"/>
  <arg name="name" default="$(arg type)"/>
  <arg name="plugin" doc="the nodelet class, e.g. coop_mapping/OdeteSim"/>
  <arg name="manager" default="" doc="nodelet manager (e.g. /coop_nodelets); '' = its own process"/>
  <arg name="required" default="false"/>
  <arg name="output" default="log"/>
  <node unless="$(eval arg('manager') != '')" pkg="coop_mapping" type="$(arg type)" name="$(arg name)"
        required="$(arg required)" output="$(arg output)"/>
  <node if="$(eval arg('manager') != '')" pkg="nodelet" type="nodelet" name="$(arg name)"
        required="$(arg required)" output="$(arg output)" args="load $(arg plugin) $(arg manager) --no-bond">
    <!-- the loader only waits: keep it off /clock (the manager's nodelets get the time) -->
    <remap from="/clock" to="/nodelet_loader/clock"/>
  </node>
</launch>
