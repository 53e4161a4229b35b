<!-- One robot's description: robot_description param + its URDF tree as static tf,
     prefixed with the robot's namespace (master1/base_link ...).
     Include it inside <group ns="ROBOT">, or pass ns:=ROBOT. -->
<launch>
  <arg name="manager" default="" doc="nodelet manager to load the node into (e.g. /coop_nodelets); '' = its own process"/>
  <arg name="type" default="master" doc="master | slave"/>
  <arg name="ns" default="" doc="robot namespace ('' = the enclosing group's)"/>
  <arg name="skip_joints" default="[]" doc="joints another node publishes (e.g. the RoSi rotation)"/>
  <group ns="$(arg ns)">
    <param name="robot_description" textfile="$(find coop_mapping)/config/urdf/odete2_$(arg type).urdf"/>
    <!-- the node's private parameters (as a process or as a nodelet) -->
    <group ns="robot_description_publisher">
      <rosparam param="skip_joints" subst_value="true">$(arg skip_joints)</rosparam>
    </group>
    <include file="$(find coop_mapping)/launch/coop_node.launch">
      <arg name="type" value="robot_description_publisher"/>
      <arg name="plugin" value="coop_mapping/RobotDescriptionPublisher"/>
      <arg name="manager" value="$(arg manager)"/>
    </include>
  </group>
</launch>
