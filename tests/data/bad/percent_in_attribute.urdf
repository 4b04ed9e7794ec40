<?xml version="1.0"?>
<!-- A '%' in an attribute value: urdfdom hands some attribute text to printf as a format string (Debian 12's
     liburdfdom-model 3.1); "%1.941303951e-11" asked printf for 941303951 digits (found by tests/fuzz). -->
<robot name="percent">
  <link name="base"/>
  <link name="l1"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 -0.09465 %1.941303951e-11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
