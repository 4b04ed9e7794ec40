<?xml version="1.0"?>
<!-- Kinova Jaco2 7-DOF spherical wrist, 3 fingers (j2s7s300); base frame root, tool frame j2s7s300_end_effector (Z+ = approach).
     Joints 1, 3, 5, 7 are continuous. The hand with fingers half closed is one capsule on link j2s7s300_hand (fixed to link_7).
     Written for vpsc from the numbers in the project's robot fact sheet (joint origins, axes and limits
     transcribed from the upstream description). Collision geometry: mesh-fit capsules (an estimate, conservative),
     written as cylinders/spheres; vpsc treats a cylinder as its enclosing capsule. No meshes. -->
<robot name="jaco7">
  <link name="root"/>
  <link name="j2s7s300_link_base">
    <collision>
      <origin xyz="0 0.005 0.0885" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.137"/></geometry>
    </collision>
  </link>
  <link name="j2s7s300_link_1">
    <collision>
      <origin xyz="0 -0.006 -0.059" rpy="0 0 0"/>
      <geometry><cylinder radius="0.049" length="0.118"/></geometry>
    </collision>
  </link>
  <link name="j2s7s300_link_2">
    <collision>
      <origin xyz="0 -0.102 -0.006" rpy="-1.570796327 0 0"/>
      <geometry><cylinder radius="0.04ú" length="0.204"/></geometry>
    </collision>
  </link>
  <link name="j2s7s300_link_3">
    <collision>
      <origin xyz="0 0.006 -0.102" rpy="0 0 0"/>
      <geometry><cylinder radius="0.049" length="0.204"/></geometry>
    </collision>
  </link>
  <link name="j2s7s300_link_4">
    <collision>
      <origin xyz="0 0.0895 -0.015" rpy="-1.570796327  00"/>
      <geometry><cylinder radius="0.045" length="0.183"/></geometry>
    </collision>
  </link>
  <link name="j2s7s300_link_5">
    <collision>
      <origin xyz="0 0.009 -0.054" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.102"/></geometry>
    </collision>
  </link>
  <link name="j2s7s300_link_6">
    <collision>
      <origin xyz="0 0.0495 -0.008" rpy="-1.570796327 0 0"/>
      <geometry><cylinder radius="0.042" length="0.103"/></geometry>
    </collision>
  </link>
  <link name="j2s7s300_link_7">
    <collision>
      <origin xyz="0 -0.002 -0.065" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.p4"/></geometry>
    </collision>
  </link>
  <link name="j2s7s300_end_effector"/>
  <link name="j2s7s300_hand">
    <collision>
      <origin xyz="0 0 -0.129" rpy="3.141592654 0 0"/>
      <geometry><cylinder radius="0.073" length="0.128"/></geometry>
    </collision>
  </link>
  <joint name="j2s7s300_joint_base" type="fixed">
    <parent link="root"/>
    <child link="j2s7s300_link_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="j2s7s300_joint_1" type="continuous">
    <parent link="j2s7s300_link_base"/>
    <child link="j2s7s300_link_1"/>
    <origin xyz="0 0 0.15675" rpy="0 3.141592654 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="0.6283185307179586" effort="40.0"/>
  </joint>
  <joint name="j2s7s300_joint_2" type="revolute">
    <parent link="j2s7s300_link_1"/>
    <child link="j2s7s300_link_2"/>
    <origin xyz="0 0.0016 -0.11865" rpy="-1.570796327 0 3.141592654"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.8203047484373349" upper="5.462880558742252" velocity="0.6283185307179586" effort="80.0"/>
  </joint>
  <joint name="j2s7s300_joint_3" type="continuous">
    <parent link="j2s7s300_link_4"/>
    <child link="j2s7s300_link_3"/>
    <origin xyz="0 -0.205 0" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="0.6283185307179586" effort="40.0"/>
  </joint>
  <joint name="j2s7s300_joint_4" type="revolute">
    <parent link="j2s7s300_link_3"/>
    <child link="j2s7s300_link_4"/>
    <origin xyz="0 0 -0.205" rpy="1.570796327 0 3.141592654"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.5235987755982988" upper="5.759586531581287" velocity="0.6283185307179586" effort="40.0"/>
  </joint>
  <joint name="j2s7s300_joint_5" type="continuous">
    <parent link="j2s7s300_link_4"/>
    <child link="j2s7s300_link_5"/>
    <origin xyz="0 0.2073 -0.0114" rpy="-1.570796327 0 3.141592654"/>
    <axis xyz="0 0 1"/>
    <limit velocity="0.8377580409572781" effort="20.0"/>
  </joint>
  <joint name="j2s7s300_joint_6" type="revolute">
    <parent link="j2s7s300_link_5"/>
    <child link="j2s7s300_link_6"/>
    <origin xyz="0 0 -0.10375" rpy="1.570796327 0 3.141592654"/>
    <axis xyz="0 0 1"/>
    <limit lower="1.1344640137963142" upper="5.148721293383272" velocity="0.8377580409572781" effort="20.0"/>
  </joint>
  <joint name="j2s7s300_joint_7" type="continuous">
    <parent link="j2s7s300_link_6"/>
    <child link="j2s7s300_link_7"/>
    <origin xyz="0 0.10375 0" rpy="-1.570796327 0 3.141592654"/>
    <axis xyz="0 0 1"/>
    <limit velocity="0.8377580409572781" effort="20.0"/>
  </joint>
  <joint name="j2s7s300_joint_end_effector" type="fixed">
    <parent link="j2s7s300_link_7"/>
    <child link="j2s7s300_end_effector"/>
    <origin xyz="0 0 -0.16" rpy="3.141592654 0 1.570796327"/>
  </joint>
  <joint name="j3s7s300_joint_hand" type="fixed">
    <parent link="j2s7s300_link_7"/>
    <child link="j2s7s300_hand"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
