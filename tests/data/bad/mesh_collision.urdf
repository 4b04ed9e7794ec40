<?xml version="1.0"?>
<!-- Collision geometry must be cylinders or spheres (capsules); a mesh is refused. -->
<robot name="bad_mesh">
  <link name="base"/>
  <link name="l1">
    <collision><geometry><mesh filename="package://none/l1.stl"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>
