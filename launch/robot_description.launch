<!-- One robot's description: robot_description param + its URDF tree as static tf,
     prefixed with the robot's namespace (master1/base_link ...).
     Include it inside <group ns="ROBOT">, or pass ns:=ROBOT. -->
<launch>
  <arg name="type" default="master" doc="master | slave"/>
  <arg name="ns" default="" doc="robot namespace ('' = the enclosing group's)"/>
  <arg name="skip_joints" default="[]" doc="joints another node publishes (e.g. the RoSi rotation)"/>
  <group ns="$(arg ns)">
    <param name="robot_description" textfile="$(find coop_mapping)/config/urdf/odete2_$(arg type).urdf"/>
    <node pkg="coop_mapping" type="robot_description_publisher" name="robot_description_publisher">
      <rosparam param="skip_joints" subst_value="true">$(arg skip_joints)</rosparam>
    </node>
  </group>
</launch>
