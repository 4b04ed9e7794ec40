<?xml version="1.0"?>
<!-- Rethink Robotics Sawyer, 7-DOF arm; base frame base, tool frame right_hand (Z+ = approach).
     The head (a revolute head_pan joint upstream) is modelled fixed at head_pan = 0: vpsc does not move it,
     but the manipulator must not hit it.
     Written for vpsc from the numbers in the project's robot fact sheet (joint origins, axes and limits
     transcribed from the upstream description). Collision geometry: mesh-fit capsules (an estimate, conservative),
     written as cylinders/spheres; vpsc treats a cylinder as its enclosing capsule. No meshes. -->
<robot name="sawyer">
  <link name="base"/>
  <link name="right_arm_base_link">
    <collision>
      <origin xyz="-0.0025 0 0.004" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.107" length="0.005"/></geometry>
    </collision>
  </link>
  <link name="right_l0">
    <collision>
      <origin xyz="0.014 0.0035 0.155" rpy="-0.2099053326 0.3202678894 -0.03402500808"/>
      <geometry><cylinder radius="0.11" length="0.2477599645"/></geometry>
    </collision>
  </link>
  <link name="right_l1">
    <collision>
      <origin xyz="0 -0.0255 0.1045" rpy="0.7692705296 0 0"/>
      <geometry><cylinder radius="0.104" length="0.08769264507"/></geometry>
    </collision>
  </link>
  <link name="right_l2">
    <collision>
      <origin xyz="0 -0.008 0.132" rpy="0 0 0"/>
      <geometry><cylinder radius="0.063" length="0.26"/></geometry>
    </collision>
  </link>
  <link name="right_l3">
    <collision>
      <origin xyz="0 -0.0205 -0.093" rpy="2.364068343 0 0"/>
      <geometry><cylinder radius="0.089" length="0.08980534505"/></geometry>
    </collision>
  </link>
  <link name="right_l4">
    <collision>
      <origin xyz="0 0.008 0.1465" rpy="-0.1110944752 0 0"/>
      <geometry><cylinder radius="0.056" length="0.2525569243"/></geometry>
    </collision>
  </link>
  <link name="right_l5">
    <collision>
      <origin xyz="0 -0.019 0.077" rpy="0 0 0"/>
      <geometry><cylinder radius="0.072" length="0.066"/></geometry>
    </collision>
  </link>
  <link name="right_l6">
    <collision>
      <origin xyz="0 0.0125 -0.011" rpy="-1.570796327 0 0"/>
      <geometry><cylinder radius="0.05" length="0.029"/></geometry>
    </collision>
  </link>
  <link name="right_hand"/>
  <link name="head">
    <collision>
      <origin xyz="0 0 0.116" rpy="-1.570796327 0 0"/>
      <geometry><cylinder radius="0.128" length="0.074"/></geometry>
    </collision>
  </link>
  <joint name="right_arm_mount" type="fixed">
    <parent link="base"/>
    <child link="right_arm_base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_j0" type="revolute">
    <parent link="right_arm_base_link"/>
    <child link="right_l0"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0503" upper="3.0503" velocity="1.74" effort="80.0"/>
  </joint>
  <joint name="right_j1" type="revolute">
    <parent link="right_l0"/>
    <child link="right_l1"/>
    <origin xyz="0.081 0.05 0.237" rpy="-1.570796327 1.570796327 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.8095" upper="2.2736" velocity="1.328" effort="80.0"/>
  </joint>
  <joint name="right_j2" type="revolute">
    <parent link="right_l1"/>
    <child link="right_l2"/>
    <origin xyz="0 -0.14 0.1425" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0426" upper="3.0426" velocity="1.957" effort="40.0"/>
  </joint>
  <joint name="right_j3" type="revolute">
    <parent link="right_l2"/>
    <child link="right_l3"/>
    <origin xyz="0 -0.042 0.26" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0439" upper="3.0439" velocity="1.957" effort="40.0"/>
  </joint>
  <joint name="right_j4" type="revolute">
    <parent link="right_l3"/>
    <child link="right_l4"/>
    <origin xyz="0 -0.125 -0.1265" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9761" upper="2.9761" velocity="3.485" effort="9.0"/>
  </joint>
  <joint name="right_j5" type="revolute">
    <parent link="right_l4"/>
    <child link="right_l5"/>
    <origin xyz="0 0.031 0.275" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9761" upper="2.9761" velocity="3.485" effort="9.0"/>
  </joint>
  <joint name="right_j6" type="revolute">
    <parent link="right_l5"/>
    <child link="right_l6"/>
    <origin xyz="0 -0.11 0.1053" rpy="-1.570796327 -0.17453 3.1416"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.7124" upper="4.7124" velocity="4.545" effort="9.0"/>
  </joint>
  <joint name="right_hand" type="fixed">
    <parent link="right_l6"/>
    <child link="right_hand"/>
    <origin xyz="0 0 0.0245" rpy="0 0 1.570796"/>
  </joint>
  <joint name="head_pan" type="fixed">
    <parent link="right_l0"/>
    <child link="head"/>
    <origin xyz="0 0 0.2965" rpy="0 0 0"/>
  </joint>
</robot>
