<?xml version="1.0"?>
<!-- The 6-DOF arm of eq. 44 of the paper, with the dimensions proposed in ERRATA.md.
     z up, metres, radians. At q = 0 (world = base_link frame):
       joint1 axis +z through (0, 0, 0)        L1 = e12
       joint2 axis +y through (0, 0, 0.4)      L2 = e31
       joint3 axis -y through (0, 0, 1.1)      L3 = e13
       joint4 axis +x through (0.35, 0, 1.1)   L4 = e23
       joint5 axis -y through (0.7, 0, 1.1)    L5 = e13
       joint6 axis +z through (0.7, 0, 1.1)    L6 = e12
       tool frame at (0.7, 0, 1.0), its z axis along world -z (the end-effector line).
     Masses and inertias are those of solid cylinders (plausible, not measured).
     See robots/README.md. -->
<robot name="paper_arm">
  <material name="grey"><color rgba="0.55 0.57 0.60 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.15 1"/></material>
  <material name="blue"><color rgba="0.20 0.40 0.80 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.18 1"/></material>
  <material name="red"><color rgba="0.85 0.15 0.15 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="8.0"/>
      <inertia ixx="0.0466667" ixy="0" ixz="0" iyy="0.0466667" iyz="0" izz="0.09"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.05"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.5" effort="150"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0582333" ixy="0" ixz="0" iyy="0.0582333" iyz="0" izz="0.0098"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.4"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.4" rpy="0 0 0"/>
      <geometry><sphere radius="0.085"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" velocity="2.5" effort="150"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.35" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.1252" ixy="0" ixz="0" iyy="0.1252" iyz="0" izz="0.0054"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.35" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.7"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.7" rpy="0 0 0"/>
      <geometry><sphere radius="0.075"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.7" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.4" upper="2.4" velocity="2.5" effort="80"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.001875" ixy="0" ixz="0" iyy="0.01625" iyz="0" izz="0.01625"/>
    </inertial>
    <visual>
      <origin xyz="0.175 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.35"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.9" upper="2.9" velocity="3.0" effort="30"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.175 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.001215" ixy="0" ixz="0" iyy="0.0128575" iyz="0" izz="0.0128575"/>
    </inertial>
    <visual>
      <origin xyz="0.175 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.35"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0.35 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="3.0" effort="20"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000373333" ixy="0" ixz="0" iyy="0.00032" iyz="0" izz="0.000373333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="3.0" effort="10"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003175" ixy="0" ixz="0" iyy="0.0003175" iyz="0" izz="0.000135"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.1"/></geometry>
      <material name="red"/>
    </visual>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link6"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.1" rpy="3.141592653589793 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
