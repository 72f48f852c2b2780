<?xml version="1.0"?>
<!--
  Kinova Gen3 (7 DoF) with the wrist force/torque sensor and the 43 x 43 x 10 mm
  contact tool of the asmc paper (as on sawyer.urdf).

  Written by urdf/generate.py from python/asmc/data/arms/gen3.toml; edit that
  file, not this one. Joint origins from the manufacturer's DH table, limits
  and masses as published, sources:
    - Kinova, 'Kinova Gen3 Ultra lightweight robot, User Guide': classic DH parameters (7 DoF), actuator ranges, speeds and torques, link masses (https://www.kinovarobotics.com/resources)
  Centres of mass where not published and all inertias are approximations
  (solid cylinders); shapes are simple primitives of our own (no meshes).

  Frames added below the flange `end_effector_link` (z out of it): ft_sensor +21.6 mm,
  tool, tool_tip +10 mm along z: the centre of the tool's contact face, z out
  of the tool (into the surface when pressing).
-->
<robot name="gen3">
  <mujoco>
    <compiler fusestatic="false" discardvisual="false" balanceinertia="true"/>
  </mujoco>

  <material name="arm"><color rgba="0.85 0.85 0.85 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>
  <material name="sensor"><color rgba="0.7 0.7 0.7 1"/></material>
  <material name="tool"><color rgba="0.2 0.4 0.8 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.697"/>
      <inertia ixx="0.00121264791667" ixy="0" ixz="0" iyy="0.00121264791667" iyz="0" izz="0.00121264791667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
  </link>

  <joint name="joint_1" type="continuous">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="3.14159265359 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="39" velocity="1.3963"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 -0.1424" rpy="0 0 0"/>
      <mass value="1.3773"/>
      <inertia ixx="0.010006777741" ixy="0" ixz="0" iyy="0.010006777741" iyz="0" izz="0.010006777741"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 -0.1424" rpy="3.14159265359 0 3.14159265359"/>
      <geometry><cylinder radius="0.036" length="0.2848"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.1424" rpy="3.14159265359 0 3.14159265359"/>
      <geometry><cylinder radius="0.036" length="0.2848"/></geometry>
    </collision>
  </link>

  <joint name="joint_2" type="revolute">
    <parent link="shoulder_link"/>
    <child link="half_arm_1_link"/>
    <origin xyz="0 0 -0.2848" rpy="-1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2497" upper="2.2497" effort="39" velocity="1.3963"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="half_arm_1_link">
    <inertial>
      <origin xyz="0 0 -0.0059" rpy="0 0 0"/>
      <mass value="1.1636"/>
      <inertia ixx="0.000831489166667" ixy="0" ixz="0" iyy="0.000831489166667" iyz="0" izz="0.000831489166667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
  </link>

  <joint name="joint_3" type="continuous">
    <parent link="half_arm_1_link"/>
    <child link="half_arm_2_link"/>
    <origin xyz="0 0 -0.0118" rpy="-1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit effort="39" velocity="1.3963"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="half_arm_2_link">
    <inertial>
      <origin xyz="0 0 -0.2104" rpy="0 0 0"/>
      <mass value="1.1636"/>
      <inertia ixx="0.0177592161587" ixy="0" ixz="0" iyy="0.0177592161587" iyz="0" izz="0.0177592161587"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 -0.2104" rpy="3.14159265359 0 3.14159265359"/>
      <geometry><cylinder radius="0.036" length="0.4208"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.2104" rpy="3.14159265359 0 3.14159265359"/>
      <geometry><cylinder radius="0.036" length="0.4208"/></geometry>
    </collision>
  </link>

  <joint name="joint_4" type="revolute">
    <parent link="half_arm_2_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 0 -0.4208" rpy="-1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5796" upper="2.5796" effort="39" velocity="1.3963"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="0 0 -0.0064" rpy="0 0 0"/>
      <mass value="0.9302"/>
      <inertia ixx="0.000664705416667" ixy="0" ixz="0" iyy="0.000664705416667" iyz="0" izz="0.000664705416667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
  </link>

  <joint name="joint_5" type="continuous">
    <parent link="forearm_link"/>
    <child link="spherical_wrist_1_link"/>
    <origin xyz="0 0 -0.0128" rpy="-1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit effort="9" velocity="1.2218"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="spherical_wrist_1_link">
    <inertial>
      <origin xyz="0 0 -0.15715" rpy="0 0 0"/>
      <mass value="0.6781"/>
      <inertia ixx="0.00592543501408" ixy="0" ixz="0" iyy="0.00592543501408" iyz="0" izz="0.00592543501408"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 -0.15715" rpy="3.14159265359 0 3.14159265359"/>
      <geometry><cylinder radius="0.036" length="0.3143"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.15715" rpy="3.14159265359 0 3.14159265359"/>
      <geometry><cylinder radius="0.036" length="0.3143"/></geometry>
    </collision>
  </link>

  <joint name="joint_6" type="revolute">
    <parent link="spherical_wrist_1_link"/>
    <child link="spherical_wrist_2_link"/>
    <origin xyz="0 0 -0.3143" rpy="-1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0996" upper="2.0996" effort="9" velocity="1.2218"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="spherical_wrist_2_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6781"/>
      <inertia ixx="0.000484558958333" ixy="0" ixz="0" iyy="0.000484558958333" iyz="0" izz="0.000484558958333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
  </link>

  <joint name="joint_7" type="continuous">
    <parent link="spherical_wrist_2_link"/>
    <child link="bracelet_link"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit effort="9" velocity="1.2218"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="bracelet_link">
    <inertial>
      <origin xyz="0 0 -0.0837" rpy="0 0 0"/>
      <mass value="0.5006"/>
      <inertia ixx="0.001422444888" ixy="0" ixz="0" iyy="0.001422444888" iyz="0" izz="0.001422444888"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 -0.0837" rpy="3.14159265359 0 3.14159265359"/>
      <geometry><cylinder radius="0.036" length="0.1674"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0837" rpy="3.14159265359 0 3.14159265359"/>
      <geometry><cylinder radius="0.036" length="0.1674"/></geometry>
    </collision>
  </link>

  <!-- the flange: z out of it -->
  <joint name="end_effector_link_joint" type="fixed">
    <parent link="bracelet_link"/>
    <child link="end_effector_link"/>
    <origin xyz="0 0 -0.1674" rpy="3.14159265359 0 0"/>
  </joint>
  <link name="end_effector_link"/>

  <!-- wrist force/torque sensor (Nano25-like); frame on its tool-side face -->
  <joint name="ft_sensor_mount" type="fixed">
    <parent link="end_effector_link"/>
    <child link="ft_sensor"/>
    <origin xyz="0 0 0.0216" rpy="0 0 0"/>
  </joint>
  <link name="ft_sensor">
    <inertial>
      <origin xyz="0 0 -0.0108" rpy="0 0 0"/>
      <mass value="0.0634"/>
      <inertia ixx="4.942e-06" ixy="0" ixz="0" iyy="4.942e-06" iyz="0" izz="4.953e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0108" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0125" length="0.0216"/></geometry>
      <material name="sensor"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0108" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0125" length="0.0216"/></geometry>
    </collision>
  </link>

  <!-- the contact tool: aluminium prism 43 x 43 x 10 mm -->
  <joint name="tool_mount" type="fixed">
    <parent link="ft_sensor"/>
    <child link="tool"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <mass value="0.0499"/>
      <inertia ixx="8.105e-06" ixy="0" ixz="0" iyy="8.105e-06" iyz="0" izz="1.5377e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.043 0.043 0.01"/></geometry>
      <material name="tool"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.043 0.043 0.01"/></geometry>
    </collision>
  </link>

  <!-- centre of the tool's contact face: the controlled frame -->
  <joint name="tool_tip" type="fixed">
    <parent link="tool"/>
    <child link="tool_tip"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/>
  </joint>
  <link name="tool_tip"/>
</robot>
