<?xml version="1.0"?>
<!-- A revolute joint must have a <limit>: this one has none. -->
<robot name="bad_no_limits">
  <link name="base"/>
  <link name="l1"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
</robot>
