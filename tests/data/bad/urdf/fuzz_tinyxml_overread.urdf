<??ооооооооооооооооооооооооооо<?xml version="1.0"?>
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
  <joint name="-2" type="continuous">
    <parent link="l1"/>
    <child link="l2"/>
    <[rigin xyz="0.05 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 -1 0"/>
  </joint>
  <joint name="slide" type="prоооооооооооооооооооооооооismaоооооооооооооооооооtо