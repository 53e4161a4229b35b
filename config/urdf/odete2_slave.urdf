<?xml version="1.0"?>
<!-- Odete2 slave (thesis 3.3.3, 6.5.1): differential drive (D = 0.50 m), SICK LMS200 planar
     laser, RoSi (an LMS200 rotating about its optical axis, frame "rosi": x = rotation axis,
     pointing forward) with its colour camera (Sony DFW-SX900, Table B.2), and three coloured
     cubes in a triangle for the visual detector (5.3.1, Alg. 5.1): two green cubes above the
     wheel axle, one yellow cube ahead. Optical frames: z forward, x right, y down. -->
<robot name="odete2_slave">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="cube_axle"><color rgba="0 0.8 0 1"/></material>
  <material name="cube_head"><color rgba="1 0.9 0 1"/></material>

  <link name="base_link">
    <visual>
      <origin xyz="0.05 0 0.25"/>
      <geometry><box size="0.70 0.55 0.40"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.05 0 0.25"/>
      <geometry><cylinder radius="0.40" length="0.40"/></geometry>
    </collision>
  </link>

  <link name="left_wheel">
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.10" length="0.04"/></geometry><material name="black"/></visual>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="left_wheel"/>
    <origin xyz="0 0.25 0.10"/><axis xyz="0 1 0"/>
  </joint>
  <link name="right_wheel">
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.10" length="0.04"/></geometry><material name="black"/></visual>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="right_wheel"/>
    <origin xyz="0 -0.25 0.10"/><axis xyz="0 1 0"/>
  </joint>

  <link name="laser">
    <visual><geometry><box size="0.156 0.155 0.21"/></geometry><material name="black"/></visual>
  </link>
  <joint name="laser_joint" type="fixed">
    <parent link="base_link"/><child link="laser"/>
    <origin xyz="0.30 0 0.30"/>
  </joint>

  <!-- RoSi: the fixed frame of the rotation unit; the scanner turns about its x axis -->
  <link name="rosi">
    <visual><geometry><box size="0.21 0.16 0.16"/></geometry><material name="black"/></visual>
  </link>
  <joint name="rosi_joint" type="fixed">
    <parent link="base_link"/><child link="rosi"/>
    <origin xyz="0.20 0 0.80"/>
  </joint>
  <link name="rosi_scanner"/>
  <joint name="rosi_rotation_joint" type="continuous">
    <parent link="rosi"/><child link="rosi_scanner"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
  </joint>
  <!-- RoSi colour camera, on top of the rotation unit, looking forward -->
  <link name="rosi_camera"/>
  <joint name="rosi_camera_joint" type="fixed">
    <parent link="rosi"/><child link="rosi_camera"/>
    <origin xyz="0.02 0 0.15"/>
  </joint>
  <link name="rosi_camera_optical"/>
  <joint name="rosi_camera_optical_joint" type="fixed">
    <parent link="rosi_camera"/><child link="rosi_camera_optical"/>
    <origin rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>

  <!-- Visual-detector cubes (5.3.1): 12 cm cubes -->
  <link name="cube_left">
    <visual><geometry><box size="0.12 0.12 0.12"/></geometry><material name="cube_axle"/></visual>
  </link>
  <joint name="cube_left_joint" type="fixed">
    <parent link="base_link"/><child link="cube_left"/>
    <origin xyz="0 0.22 1.10"/>
  </joint>
  <link name="cube_right">
    <visual><geometry><box size="0.12 0.12 0.12"/></geometry><material name="cube_axle"/></visual>
  </link>
  <joint name="cube_right_joint" type="fixed">
    <parent link="base_link"/><child link="cube_right"/>
    <origin xyz="0 -0.22 1.10"/>
  </joint>
  <link name="cube_head">
    <visual><geometry><box size="0.12 0.12 0.12"/></geometry><material name="cube_head"/></visual>
  </link>
  <joint name="cube_head_joint" type="fixed">
    <parent link="base_link"/><child link="cube_head"/>
    <origin xyz="0.32 0 1.10"/>
  </joint>
</robot>
