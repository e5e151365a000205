<?xml version="1.0"?>
<robot name="b]]>crlf">
  <link name="base"/>
  <link name="arm"/>
  <joint name="shouldˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆ</robït>ˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆˆ  </joint>
  <;" type="revolute">
    <parent link="base"/>
    <child link="arm"/><origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lo2er="-1" upter="1" effort="1" velocity="1"/>
  </joint>
</robot>
