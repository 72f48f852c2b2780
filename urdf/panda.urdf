<?xml version="1.0"?>
<!--
  Franka Emika Panda with the wrist force/torque sensor and the 43 x 43 x 10 mm
  contact tool of the asmc paper (as on sawyer.urdf).

  Written by urdf/generate.py from python/asmc/data/arms/panda.toml; edit that
  file, not this one. Joint origins from the manufacturer's DH table, limits
  and masses as published, sources:
    - Franka Control Interface documentation, 'Robot and interface specifications': Denavit-Hartenberg parameters, joint position, velocity and torque limits (https://frankaemika.github.io/docs/control_parameters.html)
    - joint acceleration and jerk limits: libfranka, include/franka/rate_limiting.h (kMaxJointAcceleration, kMaxJointJerk)
    - link masses: C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, 'Dynamic identification of the Franka Emika Panda robot with retrieval of feasible parameters using penalty-based optimization', IEEE RA-L 4(4), 2019
  Centres of mass where not published and all inertias are approximations
  (solid cylinders); shapes are simple primitives of our own (no meshes).

  Frames added below the flange `panda_link8` (z out of it): ft_sensor +21.6 mm,
  tool, tool_tip +10 mm along z: the centre of the tool's contact face, z out
  of the tool (into the surface when pressing).
-->
<robot name="panda">
  <mujoco>
    <compiler fusestatic="false" discardvisual="false" balanceinertia="true"/>
  </mujoco>

  <material name="arm"><color rgba="0.85 0.85 0.85 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>
  <material name="sensor"><color rgba="0.7 0.7 0.7 1"/></material>
  <material name="tool"><color rgba="0.2 0.4 0.8 1"/></material>

  <link name="panda_link0">
    <inertial>
      <origin xyz="0 0 0.1665" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.03042225" ixy="0" ixz="0" iyy="0.03042225" iyz="0" izz="0.03042225"/>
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
      <origin xyz="0 0 0.1665" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.333"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1665" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.333"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="panda_link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.00550917476667" ixy="0" ixz="0" iyy="0.00550917476667" iyz="0" izz="0.00550917476667"/>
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
  </link>

  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="panda_link2">
    <inertial>
      <origin xyz="0 -0.158 0" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.005965520288" ixy="0" ixz="0" iyy="0.005965520288" iyz="0" izz="0.005965520288"/>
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
      <origin xyz="0 -0.158 0" rpy="1.57079632679 1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.316"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 -0.158 0" rpy="1.57079632679 1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.316"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="panda_link3">
    <inertial>
      <origin xyz="0.04125 0 0" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.00473696743125" ixy="0" ixz="0" iyy="0.00473696743125" iyz="0" izz="0.00473696743125"/>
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
      <origin xyz="0.04125 0 0" rpy="0 1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.0825"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0.04125 0 0" rpy="0 1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.0825"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="panda_link4">
    <inertial>
      <origin xyz="-0.04125 0.192 0" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.0493521684553" ixy="0" ixz="0" iyy="0.0493521684553" iyz="0" izz="0.0493521684553"/>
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
      <origin xyz="-0.04125 0.192 0" rpy="-1.35916951803 -1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.392762332715"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="-0.04125 0.192 0" rpy="-1.35916951803 -1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.392762332715"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="panda_link5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.00135875681667" ixy="0" ixz="0" iyy="0.00135875681667" iyz="0" izz="0.00135875681667"/>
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
  </link>

  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="panda_link6">
    <inertial>
      <origin xyz="0.044 0 0" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.00257538299333" ixy="0" ixz="0" iyy="0.00257538299333" iyz="0" izz="0.00257538299333"/>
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
      <origin xyz="0.044 0 0" rpy="0 1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.088"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.044 0 0" rpy="0 1.57079632679 0"/>
      <geometry><cylinder radius="0.048" length="0.088"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="panda_link7">
    <inertial>
      <origin xyz="0 0 0.0535" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.0013637190815" ixy="0" ixz="0" iyy="0.0013637190815" iyz="0" izz="0.0013637190815"/>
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
      <origin xyz="0 0 0.0535" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.107"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0535" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.107"/></geometry>
    </collision>
  </link>

  <!-- the flange: z out of it -->
  <joint name="panda_link8_joint" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="panda_link8"/>

  <!-- wrist force/torque sensor (Nano25-like); frame on its tool-side face -->
  <joint name="ft_sensor_mount" type="fixed">
    <parent link="panda_link8"/>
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
