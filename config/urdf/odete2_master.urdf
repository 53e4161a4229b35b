<?xml version="1.0"?>
<!-- Odete2 master (thesis 3.3.1, 3.3.3, appendix B): differential drive (wheel distance
     D = 0.50 m), SICK LMS200 planar laser, Bumblebee stereo camera (12 cm baseline,
     640x480), and three high-remission beacons in a triangle for the laser detector (5.3.2):
     two above the wheel axle (the "axle base"), one ahead (the "head"). Frames follow REP-105
     and REP-103 (optical frames: z forward, x right, y down). Link names carry no robot
     prefix; the description publisher adds "<ns>/". -->
<robot name="odete2_master">
  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
  <material name="black"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="beacon"><color rgba="1 1 1 1"/></material>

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

  <!-- SICK LMS200 (Table B.3): 180 deg field of view, 80 m range -->
  <link name="laser">
    <visual><geometry><box size="0.156 0.155 0.21"/></geometry><material name="black"/></visual>
  </link>
  <joint name="laser_joint" type="fixed">
    <parent link="base_link"/><child link="laser"/>
    <origin xyz="0.30 0 0.30"/>
  </joint>

  <!-- Bumblebee (Table B.1): 160 x 40 x 50 mm, 12 cm baseline -->
  <link name="stereo_link">
    <visual><geometry><box size="0.05 0.16 0.04"/></geometry><material name="black"/></visual>
  </link>
  <joint name="stereo_joint" type="fixed">
    <parent link="base_link"/><child link="stereo_link"/>
    <origin xyz="0.20 0 1.10"/>
  </joint>
  <link name="stereo_left"/>
  <joint name="stereo_left_joint" type="fixed">
    <parent link="stereo_link"/><child link="stereo_left"/>
    <origin xyz="0 0.06 0"/>
  </joint>
  <link name="stereo_left_optical"/>
  <joint name="stereo_left_optical_joint" type="fixed">
    <parent link="stereo_left"/><child link="stereo_left_optical"/>
    <origin rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>
  <link name="stereo_right"/>
  <joint name="stereo_right_joint" type="fixed">
    <parent link="stereo_link"/><child link="stereo_right"/>
    <origin xyz="0 -0.06 0"/>
  </joint>
  <link name="stereo_right_optical"/>
  <joint name="stereo_right_optical_joint" type="fixed">
    <parent link="stereo_right"/><child link="stereo_right_optical"/>
    <origin rpy="-1.5707963267948966 0 -1.5707963267948966"/>
  </joint>

  <!-- High-remission beacons (5.3.2): cylinders r = 3 cm, 20 cm tall -->
  <link name="beacon_left">
    <visual><geometry><cylinder radius="0.03" length="0.20"/></geometry><material name="beacon"/></visual>
  </link>
  <joint name="beacon_left_joint" type="fixed">
    <parent link="base_link"/><child link="beacon_left"/>
    <origin xyz="0 0.22 0.75"/>
  </joint>
  <link name="beacon_right">
    <visual><geometry><cylinder radius="0.03" length="0.20"/></geometry><material name="beacon"/></visual>
  </link>
  <joint name="beacon_right_joint" type="fixed">
    <parent link="base_link"/><child link="beacon_right"/>
    <origin xyz="0 -0.22 0.75"/>
  </joint>
  <link name="beacon_head">
    <visual><geometry><cylinder radius="0.03" length="0.20"/></geometry><material name="beacon"/></visual>
  </link>
  <joint name="beacon_head_joint" type="fixed">
    <parent link="base_link"/><child link="beacon_head"/>
    <origin xyz="0.32 0 0.75"/>
  </joint>
</robot>
