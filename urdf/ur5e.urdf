<?xml version="1.0"?>
<!--
  Universal Robots UR5e with the wrist force/torque sensor and the 43 x 43 x 10 mm
  contact tool of the asmc paper (as on sawyer.urdf).

  Written by urdf/generate.py from python/asmc/data/arms/ur5e.toml; edit that
  file, not this one. Joint origins from the manufacturer's DH table, limits
  and masses as published, sources:
    - Universal Robots, 'DH parameters for calculations of kinematics and dynamics' (UR5e: a, d, alpha, link masses and centres of mass; https://www.universal-robots.com/articles/ur/application-installation/dh-parameters-for-calculations-of-kinematics-and-dynamics/)
    - Universal Robots, UR5e technical specifications: joint ranges +-360 deg, joint speeds 180 deg/s; joint torques 150 N m (base, shoulder, elbow) and 28 N m (wrists) as in the ur_description joint_limits.yaml of Universal Robots' ROS driver
  Centres of mass where not published and all inertias are approximations
  (solid cylinders); shapes are simple primitives of our own (no meshes).

  Frames added below the flange `flange` (z out of it): ft_sensor +21.6 mm,
  tool, tool_tip +10 mm along z: the centre of the tool's contact face, z out
  of the tool (into the surface when pressing).
-->
<robot name="ur5e">
  <mujoco>
    <compiler fusestatic="false" discardvisual="false" balanceinertia="true"/>
  </mujoco>

  <material name="arm"><color rgba="0.85 0.85 0.85 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>
  <material name="sensor"><color rgba="0.7 0.7 0.7 1"/></material>
  <material name="tool"><color rgba="0.2 0.4 0.8 1"/></material>

  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.00443333333333" ixy="0" ixz="0" iyy="0.00443333333333" iyz="0" izz="0.00443333333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="150" velocity="3.14159265359"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 0.13689" rpy="0 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.0116610588542" ixy="0" ixz="0" iyy="0.0116610588542" iyz="0" izz="0.0116610588542"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.08125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.1625"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.08125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.1625"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="150" velocity="3.14159265359"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.1285418875" ixy="0" ixz="0" iyy="0.1285418875" iyz="0" izz="0.1285418875"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.2125 0 0" rpy="0 -1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.425"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="-0.2125 0 0" rpy="0 -1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.425"/></geometry>
    </collision>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265359" upper="3.14159265359" effort="150" velocity="3.14159265359"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.2422 0 0.0265" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.0390425758867" ixy="0" ixz="0" iyy="0.0390425758867" iyz="0" izz="0.0390425758867"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.1961 0 0" rpy="0 -1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.3922"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="-0.1961 0 0" rpy="0 -1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.3922"/></geometry>
    </collision>
  </link>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="28" velocity="3.14159265359"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 0.1315" rpy="0 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.00326161494167" ixy="0" ixz="0" iyy="0.00326161494167" iyz="0" izz="0.00326161494167"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.06665" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.1333"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.06665" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.1333"/></geometry>
    </collision>
  </link>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="28" velocity="3.14159265359"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 0.0979" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.00224684308333" ixy="0" ixz="0" iyy="0.00224684308333" iyz="0" izz="0.00224684308333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.04985" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.0997"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.04985" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.0997"/></geometry>
    </collision>
  </link>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="28" velocity="3.14159265359"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.098441" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.0006302382" ixy="0" ixz="0" iyy="0.0006302382" iyz="0" izz="0.0006302382"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0.0498" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.0996"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0498" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.0996"/></geometry>
    </collision>
  </link>

  <!-- the flange: z out of it -->
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
  <link name="flange"/>

  <!-- wrist force/torque sensor (Nano25-like); frame on its tool-side face -->
  <joint name="ft_sensor_mount" type="fixed">
    <parent link="flange"/>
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
