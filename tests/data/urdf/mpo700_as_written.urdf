<?xml version="1.0"?>
<!-- The MPO-700-like base of swmr/data/mpo700.urdf (4 steerable wheels at (+-0.24, +-0.19) m,
     d = 0.045 m, r_w = 0.09 m), its joints written as xacro-expanded URDFs write them: a
     clockwise (0 0 -1) steer axis, a mirrored axle (0 -1 0), a module frame rotated about z
     (rpy 0 0 1.5708), a frame flipped about x (rpy 3.1416 0 0) with the drive joint's own
     rpy 1.5708 0 0 and axis z. Written by hand for swmr's tests (licence: as swmr's). -->
<robot name="mpo700_as_written">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.15"/><mass value="60"/><inertia ixx="1.2" iyy="1.5" izz="2.0" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.15"/><geometry><box size="0.48 0.38 0.1"/></geometry></collision>
  </link>
  <!-- fl: steer axis -z: positive steer is clockwise -->
  <joint name="fl_steer" type="continuous">
    <parent link="base_link"/><child link="fl_steer_link"/>
    <origin xyz="0.24 0.19 0.09" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit effort="20" velocity="2.0"/>
  </joint>
  <link name="fl_steer_link">
    <inertial><mass value="1"/><inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="fl_drive" type="continuous">
    <parent link="fl_steer_link"/><child link="fl_wheel"/>
    <origin xyz="0 -0.045 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="30" velocity="10.0"/>
  </joint>
  <link name="fl_wheel">
    <inertial><mass value="2"/><inertia ixx="0.004" iyy="0.008" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></collision>
  </link>
  <!-- fr: mirrored axle -y: a positive drive rate rolls it backward -->
  <joint name="fr_steer" type="continuous">
    <parent link="base_link"/><child link="fr_steer_link"/>
    <origin xyz="0.24 -0.19 0.09" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit effort="20" velocity="2.0"/>
  </joint>
  <link name="fr_steer_link">
    <inertial><mass value="1"/><inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="fr_drive" type="continuous">
    <parent link="fr_steer_link"/><child link="fr_wheel"/>
    <origin xyz="0 -0.045 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit effort="30" velocity="10.0"/>
  </joint>
  <link name="fr_wheel">
    <inertial><mass value="2"/><inertia ixx="0.004" iyy="0.008" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="-1.5708 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></visual>
    <collision><origin rpy="-1.5708 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></collision>
  </link>
  <!-- rr: module frame rotated +90 deg about z: heads forward at joint position -1.5708 -->
  <joint name="rr_steer" type="continuous">
    <parent link="base_link"/><child link="rr_steer_link"/>
    <origin xyz="-0.24 -0.19 0.09" rpy="0 0 1.5708"/><axis xyz="0 0 1"/>
    <limit effort="20" velocity="2.0"/>
  </joint>
  <link name="rr_steer_link">
    <inertial><mass value="1"/><inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="rr_drive" type="continuous">
    <parent link="rr_steer_link"/><child link="rr_wheel"/>
    <origin xyz="0 -0.045 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="30" velocity="10.0"/>
  </joint>
  <link name="rr_wheel">
    <inertial><mass value="2"/><inertia ixx="0.004" iyy="0.008" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></visual>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></collision>
  </link>
  <!-- rl: frame flipped about x (its z down: steer axis -z in the base), the axle as the drive joint's z -->
  <joint name="rl_steer" type="continuous">
    <parent link="base_link"/><child link="rl_steer_link"/>
    <origin xyz="-0.24 0.19 0.09" rpy="3.1416 0 0"/><axis xyz="0 0 1"/>
    <limit effort="20" velocity="2.0"/>
  </joint>
  <link name="rl_steer_link">
    <inertial><mass value="1"/><inertia ixx="0.002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="rl_drive" type="continuous">
    <parent link="rl_steer_link"/><child link="rl_wheel"/>
    <origin xyz="0 0.045 0" rpy="1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit effort="30" velocity="10.0"/>
  </joint>
  <link name="rl_wheel">
    <inertial><mass value="2"/><inertia ixx="0.004" iyy="0.008" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin rpy="0 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></visual>
    <collision><origin rpy="0 0 0"/><geometry><cylinder radius="0.09" length="0.04"/></geometry></collision>
  </link></robot>
