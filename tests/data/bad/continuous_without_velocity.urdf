<?xml version="1.0"?>
<!-- A continuous joint with velocity 0: vpsc needs a velocity limit for the per-update clamp. -->
<robot name="bad_no_velocity">
  <link name="base"/>
  <link name="l1"/>
  <joint name="j1" type="continuous">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="10" velocity="0"/>
  </joint>
</robot>
