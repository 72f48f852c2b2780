<?xml version="1.0"?>
<!--
  Rethink Robotics Sawyer (7R) with a wrist force/torque sensor and the
  43 x 43 x 10 mm contact tool of the asmc paper.

  Written for the asmc project. Joint origins, axes, limits, masses, centres of
  mass and inertias are those of Rethink's public sawyer_description
  (Apache-2.0), expanded with pedestal:=true gazebo:=false; the head is fixed
  on right_l0 (its pan joint is not part of the arm). Visual and collision
  shapes are simple primitives of our own (no mesh files). Joint damping and
  dry friction are the MuJoCo Menagerie's simulation values.

  Frames added by asmc below the robot's endpoint `right_hand` (z out of the
  flange), all axes aligned with right_hand:
    right_hand -> ft_sensor : +21.6 mm along z. ATI Nano25-like sensor
                              (diameter 25 mm, height 21.6 mm, 63.4 g), assumed
                              bolted to the flange with no adapter. The
                              ft_sensor frame sits on the sensor's tool-side
                              face, where its wrench is referenced.
    ft_sensor  -> tool      : identity. The tool body, an aluminium prism
                              43 x 43 x 10 mm (49.9 g) mounted on that face.
    tool       -> tool_tip  : +10 mm along z, the centre of the tool's contact
                              face; z points out of the tool (into the surface
                              when pressing).
  right_hand -> tool_tip is therefore a pure translation of 31.6 mm along z.

  This file is the single source of geometry for asmc's Rust kinematics and
  for its MuJoCo model (MuJoCo reads the <mujoco> element below).
-->
<robot name="sawyer">
  <mujoco>
    <compiler fusestatic="false" discardvisual="false" balanceinertia="true"/>
  </mujoco>

  <material name="red"><color rgba="0.55 0.05 0.05 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>
  <material name="sensor"><color rgba="0.7 0.7 0.7 1"/></material>
  <material name="tool"><color rgba="0.2 0.4 0.8 1"/></material>

  <link name="right_arm_base_link">
    <inertial>
      <origin xyz="-0.0006241 -2.8025e-05 0.065404" rpy="0 0 0"/>
      <mass value="2.0687"/>
      <inertia ixx="0.0067599" ixy="-4.2024e-05" ixz="-6.1904e-07" iyy="0.0067877" iyz="1.5888e-05" izz="0.0074031"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.12"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.12"/></geometry>
    </collision>
  </link>

  <joint name="right_j0" type="revolute">
    <parent link="right_arm_base_link"/>
    <child link="right_l0"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0503" upper="3.0503" effort="80" velocity="1.74"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="right_l0">
    <inertial>
      <origin xyz="0.024366 0.010969 0.14363" rpy="0 0 0"/>
      <mass value="5.3213"/>
      <inertia ixx="0.053314" ixy="0.0047093" ixz="0.011734" iyy="0.057902" iyz="0.0080179" izz="0.023659"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.23"/></geometry>
      <material name="red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.23"/></geometry>
    </collision>
  </link>

  <joint name="head_pan" type="fixed">
    <parent link="right_l0"/>
    <child link="head"/>
    <origin xyz="0 0 0.2965" rpy="0 0 0"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.0053207 -2.6549e-05 0.1021" rpy="0 0 0"/>
      <mass value="1.5795"/>
      <inertia ixx="0.011833" ixy="-4.4669e-06" ixz="4.9425e-05" iyy="0.0082709" iyz="4.2124e-07" izz="0.0049661"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.06 0.22 0.16"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0.03 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.06 0.22 0.16"/></geometry>
    </collision>
  </link>

  <joint name="right_j1" type="revolute">
    <parent link="right_l0"/>
    <child link="right_l1"/>
    <origin xyz="0.081 0.05 0.237" rpy="-1.57079632679 1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.8095" upper="2.2736" effort="80" velocity="1.328"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="right_l1">
    <inertial>
      <origin xyz="-0.0030849 -0.026811 0.092521" rpy="0 0 0"/>
      <mass value="4.505"/>
      <inertia ixx="0.022398" ixy="-0.00023986" ixz="-0.00029362" iyy="0.014613" iyz="-0.0060875" izz="0.017295"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.16"/></geometry>
      <material name="red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.16"/></geometry>
    </collision>
  </link>

  <joint name="right_j2" type="revolute">
    <parent link="right_l1"/>
    <child link="right_l2"/>
    <origin xyz="0 -0.14 0.1425" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0426" upper="3.0426" effort="40" velocity="1.957"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="right_l2">
    <inertial>
      <origin xyz="-0.00016044 -0.014967 0.13582" rpy="0 0 0"/>
      <mass value="1.745"/>
      <inertia ixx="0.025506" ixy="4.4101e-06" ixz="1.4955e-05" iyy="0.0253" iyz="-0.0033204" izz="0.0034179"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.28"/></geometry>
      <material name="red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.28"/></geometry>
    </collision>
  </link>

  <joint name="right_j3" type="revolute">
    <parent link="right_l2"/>
    <child link="right_l3"/>
    <origin xyz="0 -0.042 0.26" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0439" upper="3.0439" effort="40" velocity="1.957"/>
    <dynamics damping="0.1" friction="0.3"/>
  </joint>
  <link name="right_l3">
    <inertial>
      <origin xyz="-0.0048135 -0.0281 -0.084154" rpy="0 0 0"/>
      <mass value="2.5097"/>
      <inertia ixx="0.01016" ixy="-9.7452e-06" ixz="0.00026624" iyy="0.0065685" iyz="0.0030316" izz="0.0069078"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.16"/></geometry>
      <material name="red"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.16"/></geometry>
    </collision>
  </link>

  <joint name="right_j4" type="revolute">
    <parent link="right_l3"/>
    <child link="right_l4"/>
    <origin xyz="0 -0.125 -0.1265" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9761" upper="2.9761" effort="9" velocity="3.485"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="right_l4">
    <inertial>
      <origin xyz="-0.0018844 0.0069001 0.1341" rpy="0 0 0"/>
      <mass value="1.1136"/>
      <inertia ixx="0.013557" ixy="1.8109e-05" ixz="0.00013523" iyy="0.013555" iyz="0.0010561" izz="0.0013658"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.28"/></geometry>
      <material name="red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.28"/></geometry>
    </collision>
  </link>

  <joint name="right_j5" type="revolute">
    <parent link="right_l4"/>
    <child link="right_l5"/>
    <origin xyz="0 0.031 0.275" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9761" upper="2.9761" effort="9" velocity="3.485"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="right_l5">
    <inertial>
      <origin xyz="0.0061133 -0.023697 0.076416" rpy="0 0 0"/>
      <mass value="1.5625"/>
      <inertia ixx="0.0047328" ixy="0.00011526" ixz="4.6269e-05" iyy="0.0029676" iyz="-0.0011557" izz="0.0031762"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.12"/></geometry>
      <material name="red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.12"/></geometry>
    </collision>
  </link>

  <joint name="right_j6" type="revolute">
    <parent link="right_l5"/>
    <child link="right_l6"/>
    <origin xyz="0 -0.11 0.1053" rpy="-1.57079632679 -0.17453 3.1416"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.7124" upper="4.7124" effort="9" velocity="4.545"/>
    <dynamics damping="0.1" friction="0.1"/>
  </joint>
  <link name="right_l6">
    <inertial>
      <origin xyz="-8.0726e-06 0.0085838 -0.0049566" rpy="0 0 0"/>
      <mass value="0.3292"/>
      <inertia ixx="0.00031105" ixy="1.4771e-06" ixz="-3.7074e-07" iyy="0.00021549" iyz="-8.4533e-06" izz="0.00035976"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.05"/></geometry>
    </collision>
  </link>

  <!-- the robot's endpoint frame (Intera "right_hand"): z out of the flange -->
  <joint name="right_hand" type="fixed">
    <parent link="right_l6"/>
    <child link="right_hand"/>
    <origin xyz="0 0 0.0245" rpy="0 0 1.570796"/>
  </joint>
  <link name="right_hand"/>

  <!-- wrist force/torque sensor (Nano25-like); frame on its tool-side face -->
  <joint name="ft_sensor_mount" type="fixed">
    <parent link="right_hand"/>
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
