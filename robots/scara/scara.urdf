<?xml version="1.0"?>
<!--
  6-DOF SCARA lab arm (plantbench). Geometry and masses of a small student-built arm:
  aluminium links, a 12 V gearmotor at the shoulder and the elbow, a lead-screw quill, and a
  hobby-servo wrist with a clamp. Where each number comes from is in scara.toml / README.md.
  Frames: z up, joint 1 and 2 about z, joint 3 along z (negative = down).
  Inertias are solid-box / solid-cylinder values about the link's centre of mass.
-->
<robot name="scara">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="3.0"/>
      <inertia ixx="0.0273" iyy="0.0273" izz="0.0096" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.15"/>
      <geometry><cylinder radius="0.08" length="0.30"/></geometry>
    </collision>
  </link>

  <!-- Shoulder: 1.2 kg aluminium arm 0.25 m long (box 0.25 x 0.06 x 0.04). -->
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.30" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.356194" upper="2.356194" effort="12" velocity="4.8"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.125 0 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.00052" iyy="0.00641" izz="0.00661" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0.125 0 0.02"/>
      <geometry><box size="0.25 0.06 0.04"/></geometry>
    </collision>
  </link>

  <!-- Elbow: 0.8 kg arm 0.20 m long (box 0.20 x 0.05 x 0.04), on top of link 1. -->
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.25 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.356194" upper="2.356194" effort="12" velocity="4.8"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.10 0 0.02"/>
      <mass value="0.8"/>
      <inertia ixx="0.000273" iyy="0.002773" izz="0.002833" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0.10 0 0.02"/>
      <geometry><box size="0.20 0.05 0.04"/></geometry>
    </collision>
  </link>

  <!-- Quill: 0.3 kg steel rod (cylinder r 10 mm, 0.20 m) on a lead screw, stroke 100 mm down. -->
  <joint name="joint3" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.20 0 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.10" upper="0.0" effort="60" velocity="0.3"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 -0.05"/>
      <mass value="0.3"/>
      <inertia ixx="0.001008" iyy="0.001008" izz="0.000015" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.05"/>
      <geometry><cylinder radius="0.01" length="0.20"/></geometry>
    </collision>
  </link>

  <!-- Wrist roll: HS-475HB servo housing, 0.12 kg (box 0.04 x 0.04 x 0.04). -->
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="1.5708" effort="0.43" velocity="4.55"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 -0.02"/>
      <mass value="0.12"/>
      <inertia ixx="0.000032" iyy="0.000032" izz="0.000032" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.02"/>
      <geometry><box size="0.04 0.04 0.04"/></geometry>
    </collision>
  </link>

  <!-- Wrist pitch: bracket with the clamp servo, 0.08 kg (box 0.03 x 0.03 x 0.05). -->
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="0.43" velocity="4.55"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 -0.025"/>
      <mass value="0.08"/>
      <inertia ixx="0.0000227" iyy="0.0000227" izz="0.000012" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.025"/>
      <geometry><box size="0.03 0.03 0.05"/></geometry>
    </collision>
  </link>

  <!-- Clamp: one moving jaw, 0.02 kg (box 0.01 x 0.01 x 0.05), opens 0..60 deg. -->
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0.012 -0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.0472" effort="0.43" velocity="4.55"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 -0.025"/>
      <mass value="0.02"/>
      <inertia ixx="0.0000043" iyy="0.0000043" izz="0.00000033" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.025"/>
      <geometry><box size="0.01 0.01 0.05"/></geometry>
    </collision>
  </link>
</robot>
