<?xml version="1.0"?>
<!-- A small test robot: every supported joint type, axes of both signs, rotated origins. -->
<robot name="mixed">
  <link name="base_link"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="l3"/>
  <link name="l4"/>
  <link name="l5"/>
  <link name="flange"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="l1"/>
    <origin xyz="0.01 -0.02 0.3" rpy="0.1 -0.2 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.05 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.4 0.001 -0.002" rpy="0 0 -0.5"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.25" effort="100" velocity="0.5"/>
  </joint>
  <joint name="bracket" type="fixed">
    <parent link="l3"/>
    <child link="l4"/>
    <origin xyz="0 0 0.07" rpy="3.141592653589793 0.4 2.5"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="l4"/>
    <child link="l5"/>
    <origin xyz="0 0.1 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-2" upper="2.5" effort="5" velocity="2"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="l5"/>
    <child link="flange"/>
    <origin xyz="0 0 0.08" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 -2"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/>
  </joint>
</robot>
