<?xml version="1.0"?>
<!-- The biped legs of eq. 47 of the paper, in the paper's scene coordinates and units (ERRATA.md):
     y up, x forward, z lateral (+z is the robot's right). Root link = pelvis, whose origin is the
     pelvis centre (the paper's end effector "center of the hip"). Each leg: hip point at
     z = -/+0.4 from the pelvis centre (left = -z, right = +z), thigh 2.2, shin 2.2,
     ankle point 0.4 above the sole. At q = 0 the legs are straight.

     The tree runs pelvis -> foot, but the paper's chain runs FOOT -> PELVIS (L1 nearest the
     foot). Moving the pelvis relative to the fixed foot by +q about the paper's line L_i is
     the URDF joint angle +q about the axis -L_i, so every URDF axis below is the NEGATIVE of
     the paper's line direction. With chain coordinate = URDF joint angle, the foot -> pelvis
     chain then has exactly the lines of eq. 47 at q = 0:
       L1 = e32 (-x) ankle_roll, L2 = e12 (+z) ankle_pitch, L3 = e21 (-z) knee,
       L4 = e13 (-y) hip_yaw,    L5 = e32 (-x) hip_roll,    L6 = e12 (+z) hip_pitch.
     Masses and inertias are those of boxes in paper units (plausible, not measured).
     See robots/README.md. -->
<robot name="paper_biped">
  <material name="grey"><color rgba="0.55 0.57 0.60 1"/></material>
  <material name="orange"><color rgba="0.95 0.55 0.15 1"/></material>
  <material name="blue"><color rgba="0.20 0.40 0.80 1"/></material>
  <material name="green"><color rgba="0.20 0.65 0.35 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.18 1"/></material>

  <link name="pelvis">
    <inertial>
      <origin xyz="0 0.15 0" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="1.40833" ixy="0" ixz="0" iyy="1.40833" iyz="0" izz="0.416667"/>
    </inertial>
    <visual>
      <origin xyz="0 0.15 0" rpy="0 0 0"/>
      <geometry><box size="0.5 0.5 1.2000000000000002"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="pelvis_centre_joint" type="fixed">
    <parent link="pelvis"/>
    <child link="pelvis_centre"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="pelvis_centre"/>

  <!-- paper L6 = e12 (+z): URDF axis -z -->
  <joint name="left_hip_pitch" type="revolute">
    <parent link="pelvis"/>
    <child link="left_hip_pitch_link"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.6" upper="0.8" velocity="3.0" effort="300"/>
  </joint>
  <link name="left_hip_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00333333" ixy="0" ixz="0" iyy="0.00333333" iyz="0" izz="0.00333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <!-- paper L5 = e32 (-x): URDF axis +x -->
  <joint name="left_hip_roll" type="revolute">
    <parent link="left_hip_pitch_link"/>
    <child link="left_hip_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" velocity="3.0" effort="300"/>
  </joint>
  <link name="left_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00333333" ixy="0" ixz="0" iyy="0.00333333" iyz="0" izz="0.00333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.22"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <!-- paper L4 = e13 (-y): URDF axis +y -->
  <joint name="left_hip_yaw" type="revolute">
    <parent link="left_hip_roll_link"/>
    <child link="left_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" velocity="3.0" effort="300"/>
  </joint>
  <link name="left_thigh">
    <inertial>
      <origin xyz="0 -1.1 0" rpy="0 0 0"/>
      <mass value="7.0"/>
      <inertia ixx="2.87583" ixy="0" ixz="0" iyy="0.105" iyz="0" izz="2.87583"/>
    </inertial>
    <visual>
      <origin xyz="0 -1.1 0" rpy="0 0 0"/>
      <geometry><box size="0.3 2.2 0.3"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 -2.2 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.2"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <!-- paper L3 = e21 (-z): URDF axis +z -->
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shin"/>
    <origin xyz="0 -2.2 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="0.0" velocity="3.0" effort="300"/>
  </joint>
  <link name="left_shin">
    <inertial>
      <origin xyz="0 -1.1 0" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="1.4299" ixy="0" ixz="0" iyy="0.0364583" iyz="0" izz="1.4299"/>
    </inertial>
    <visual>
      <origin xyz="0 -1.1 0" rpy="0 0 0"/>
      <geometry><box size="0.25 2.2 0.25"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 -2.2 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.17"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <!-- paper L2 = e12 (+z): URDF axis -z -->
  <joint name="left_ankle_pitch" type="revolute">
    <parent link="left_shin"/>
    <child link="left_ankle_link"/>
    <origin xyz="0 -2.2 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.2" upper="0.8" velocity="3.0" effort="300"/>
  </joint>
  <link name="left_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001875" ixy="0" ixz="0" iyy="0.001875" iyz="0" izz="0.001875"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.15 0.15 0.15"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <!-- paper L1 = e32 (-x): URDF axis +x -->
  <joint name="left_ankle_roll" type="revolute">
    <parent link="left_ankle_link"/>
    <child link="left_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" velocity="3.0" effort="300"/>
  </joint>
  <link name="left_foot">
    <inertial>
      <origin xyz="0.15 -0.325 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0225" ixy="0" ixz="0" iyy="0.12025" iyz="0" izz="0.10225"/>
    </inertial>
    <visual>
      <origin xyz="0.15 -0.325 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.15 0.45"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 -0.2 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.4"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="left_sole_joint" type="fixed">
    <parent link="left_foot"/>
    <child link="left_sole"/>
    <origin xyz="0 -0.4 0" rpy="0 0 0"/>
  </joint>
  <link name="left_sole"/>

  <!-- paper L6 = e12 (+z): URDF axis -z -->
  <joint name="right_hip_pitch" type="revolute">
    <parent link="pelvis"/>
    <child link="right_hip_pitch_link"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.6" upper="0.8" velocity="3.0" effort="300"/>
  </joint>
  <link name="right_hip_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00333333" ixy="0" ixz="0" iyy="0.00333333" iyz="0" izz="0.00333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <!-- paper L5 = e32 (-x): URDF axis +x -->
  <joint name="right_hip_roll" type="revolute">
    <parent link="right_hip_pitch_link"/>
    <child link="right_hip_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" velocity="3.0" effort="300"/>
  </joint>
  <link name="right_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00333333" ixy="0" ixz="0" iyy="0.00333333" iyz="0" izz="0.00333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.2"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.22"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <!-- paper L4 = e13 (-y): URDF axis +y -->
  <joint name="right_hip_yaw" type="revolute">
    <parent link="right_hip_roll_link"/>
    <child link="right_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" velocity="3.0" effort="300"/>
  </joint>
  <link name="right_thigh">
    <inertial>
      <origin xyz="0 -1.1 0" rpy="0 0 0"/>
      <mass value="7.0"/>
      <inertia ixx="2.87583" ixy="0" ixz="0" iyy="0.105" iyz="0" izz="2.87583"/>
    </inertial>
    <visual>
      <origin xyz="0 -1.1 0" rpy="0 0 0"/>
      <geometry><box size="0.3 2.2 0.3"/></geometry>
      <material name="green"/>
    </visual>
    <visual>
      <origin xyz="0 -2.2 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.2"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <!-- paper L3 = e21 (-z): URDF axis +z -->
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shin"/>
    <origin xyz="0 -2.2 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="0.0" velocity="3.0" effort="300"/>
  </joint>
  <link name="right_shin">
    <inertial>
      <origin xyz="0 -1.1 0" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="1.4299" ixy="0" ixz="0" iyy="0.0364583" iyz="0" izz="1.4299"/>
    </inertial>
    <visual>
      <origin xyz="0 -1.1 0" rpy="0 0 0"/>
      <geometry><box size="0.25 2.2 0.25"/></geometry>
      <material name="green"/>
    </visual>
    <visual>
      <origin xyz="0 -2.2 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.17"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <!-- paper L2 = e12 (+z): URDF axis -z -->
  <joint name="right_ankle_pitch" type="revolute">
    <parent link="right_shin"/>
    <child link="right_ankle_link"/>
    <origin xyz="0 -2.2 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.2" upper="0.8" velocity="3.0" effort="300"/>
  </joint>
  <link name="right_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001875" ixy="0" ixz="0" iyy="0.001875" iyz="0" izz="0.001875"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.15 0.15 0.15"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <!-- paper L1 = e32 (-x): URDF axis +x -->
  <joint name="right_ankle_roll" type="revolute">
    <parent link="right_ankle_link"/>
    <child link="right_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" velocity="3.0" effort="300"/>
  </joint>
  <link name="right_foot">
    <inertial>
      <origin xyz="0.15 -0.325 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0225" ixy="0" ixz="0" iyy="0.12025" iyz="0" izz="0.10225"/>
    </inertial>
    <visual>
      <origin xyz="0.15 -0.325 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.15 0.45"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 -0.2 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.4"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="right_sole_joint" type="fixed">
    <parent link="right_foot"/>
    <child link="right_sole"/>
    <origin xyz="0 -0.4 0" rpy="0 0 0"/>
  </joint>
  <link name="right_sole"/>
</robot>
