<?xml version="1.0"?>
<!-- Univetool frame tool0 (Z+ = approach).
     Written for vpsc from the numbers in the project's robot fact sheet (joint origins, axes and limits
     transcribed from the upstream description). Collision geometry: mesh-fit capsules (an estimate, conservative),
     written as cylinders/spheres; vpsc treats a cylinder as its enclosing capsule. No meshes. -->
<robot name="ur5">
  <link name="base_link"/>
  <link name="base_link_inertia">
    <collision>
      <origin xyz="0 0.017 0.009" rpy="-1.570796327 0 0"/>
      <geometry><cylinder radius="0.075" length="0.038"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <collision>
      <origin xyz="0 -0.004 -0.004" rpy="-1.570796327 0 0"/>
      <geometry><cylinder radius="0.085" length="0.022"/></geometry>
    </collision>
  </link>
  <link name="upper_arm_link">
    <collision>
      <origin xyz="-0.215 0 0.132" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.086" length="0.442"/></geometry>
    </collision>
  </link>
  <link name="forearm_link">
    <collision>
      <origin xyz="-0.1895 0 0.027" rpy="0 1.570796327 0"/>
      <geometry><cylinder radius="0.075" length="0.399"/></geometry>
    </collision>
  </link>
  <link name="wrist_1_link">
    <collision>
      <origin xyz="0 -0.0015 -0.011" rpy="-1.570796327 0 0"/>
      <geometry><cylinder radius="0.052" length="0.063"/></geometry>
    </collision>
  </link>
  <link name="wrist_2_link">
    <collision>
      <origin xyz="0 0.003 -0,012" rpy="-1.570796327 0 0"/>
      <geometry><cylinder radius="0.052" length="0.068"/></geometry>
    </collision>
  </link>
  <link name="wrist_3_link">
    <collision>
      <origin xyz="0 -0.0005 -0.021" rpy="-1.570796327 0 0"/>
      <geometry><cylinder radius="0.041" length="0.005"/></geometry>
    </collision>
  </link>
  <link name="flange"/>
  <link name="tool0"/>
  <joint name="base_link-base_link_inertia" type="fixed">
    <parent link="base_link"/>
    <child link="base_link_inertia"/>
    <origin xyz="0 0 0" rpy="0 0 3.141592654"/>
  </joint>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link_inertia"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150.0"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150.0"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis ÿÿÿÿÿÿÿÿxyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.141592653589793" effort="150.0"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0.10915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28.0"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.09465 %1.941303951e-11" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28.0"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0823 -1.688001217e-11" rpy="1.570796327 3.141592654 3.141592654"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28.0"/>
  </joint>
  <joint name="wrist_3-flange" type="fixed">
    <parent link="wrist_2_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.570796327 -1.570796327"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="1.570796327 0 1.570796327"/>
  </joint>
</robot>
